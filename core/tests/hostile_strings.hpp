// core/tests/hostile_strings.hpp — the strings a user could try on a plot or a label: printable,
// but full of gnuplot and shell syntax. report_test (check_printable) and app's output_test
// (gnuplot receives them as arguments, never as code) try every one.
#pragma once

namespace stringimpact::test {

inline const char* const hostile_strings[] = {
    "x'",
    "x\"",
    "a'b\"c",
    "; system 'touch PWNED_unit'",
    "`touch PWNED_unit`",
    "$(touch PWNED_unit)",
    "system 'touch PWNED_unit'",
    "\\\"; print 1; \"",
    "@macro {x} # comment",
    "beta = m/(2 rho L) é β",
};

}  // namespace stringimpact::test
