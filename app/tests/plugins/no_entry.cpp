// app/tests/plugins/no_entry.cpp — a shared library that is not a stringimpact plugin: it has
// no stringimpact_plugin_entry (app/tests/plugins_test.sh).
extern "C" __attribute__((visibility("default"))) int not_a_plugin() { return 42; }
