#pragma once
// The bounds of the numeric options of every command, as CLI11 validators: a value out of bounds
// is a usage error of one short line that names the option, the bound and the value as typed,
//   vita: error: --epochs: must be > 0, got -3 (see 'vita train --help')
// where CLI11's own range validators print their bounds in full (the largest double has 309
// digits). A value that is not a number passes on to the option's conversion, whose "Could not
// convert: --epochs = many" names the option too. NaN and infinities are out of every bound.
//
//   cmd->add_option("--epochs", run->epochs, "…")->check(vita::app::greater_than(0));
//   cmd->add_option("--distortion", d, "…")->check(vita::app::in_interval({0, true}, {1, false}));  // [0, 1)
#include <cmath>
#include <cstdlib>
#include <functional>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

namespace vita::app {

/// One end of an interval: its value and whether the value itself is allowed.
struct bound
{
    double value;
    bool inclusive = true;
};

namespace detail {

/// A bound as one writes it: "0", "0.5", "1e+09" (six significant digits).
inline std::string bound_text(double x)
{
    std::ostringstream s;
    s << x;
    return s.str();
}

/// The validator of every numeric option: accepts a finite number for which `within` holds;
/// otherwise "must be <requirement>, got <value>". `requirement` is also the option's type in --help.
inline CLI::Validator numeric_bound(std::function<bool(double)> within, const std::string& requirement)
{
    return CLI::Validator(
        [within, requirement](std::string& value) -> std::string {
            char* end = nullptr;
            const double x = std::strtod(value.c_str(), &end);
            if (end == value.c_str() || *end != '\0')
                return {};  // not a number: the conversion reports it
            if (std::isfinite(x) && within(x))
                return {};
            return "must be " + requirement + ", got " + value;
        },
        requirement);
}

}  // namespace detail

/// x >= lo.
inline CLI::Validator at_least(double lo)
{
    return detail::numeric_bound([lo](double x) { return x >= lo; }, ">= " + detail::bound_text(lo));
}

/// x > lo.
inline CLI::Validator greater_than(double lo)
{
    return detail::numeric_bound([lo](double x) { return x > lo; }, "> " + detail::bound_text(lo));
}

/// x in the interval from lo to hi, each end closed or open: "in [0, 1)".
inline CLI::Validator in_interval(bound lo, bound hi)
{
    return detail::numeric_bound(
        [lo, hi](double x) {
            return (lo.inclusive ? x >= lo.value : x > lo.value) && (hi.inclusive ? x <= hi.value : x < hi.value);
        },
        std::string("in ") + (lo.inclusive ? "[" : "(") + detail::bound_text(lo.value) + ", " +
            detail::bound_text(hi.value) + (hi.inclusive ? "]" : ")"));
}

}  // namespace vita::app
