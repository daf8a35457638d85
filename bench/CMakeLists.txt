add_executable(bench_moc bench_moc.cpp)
target_link_libraries(bench_moc PRIVATE stringimpact::registry)
