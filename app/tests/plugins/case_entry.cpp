// app/tests/plugins/case_entry.cpp — the entry point of one test plugin: the descriptor of
// test_plugin_solvers.cpp for the case TEST_PLUGIN_CASE (a string literal).
struct stringimpact_plugin_v1;
const stringimpact_plugin_v1* test_plugin_descriptor(const char* which);

extern "C" __attribute__((visibility("default"))) const stringimpact_plugin_v1*
stringimpact_plugin_entry() {
  return test_plugin_descriptor(TEST_PLUGIN_CASE);
}
