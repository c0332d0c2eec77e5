#pragma once
/// @file
/// The exception types vita throws for bad runtime input.
///
/// Every error names the argument, what was seen and what was expected, so that a message alone
/// tells the user what to fix: "vita: argument 'logits' has shape (2, 3, 8) but expected (B, K, H, W)".

#include <stdexcept>
#include <string>

namespace vita {

/// Base of every vita error; `what()` starts with "vita: ".
class error : public std::invalid_argument
{
public:
    explicit error(const std::string& message) : std::invalid_argument("vita: " + message) {}
};

/// An argument's shape (rank or extents) does not match what the function expects.
class shape_error : public error
{
public:
    using error::error;
};

/// An argument's value is out of range or not finite (NaN/Inf logits, negative parameters, ...).
class argument_error : public error
{
public:
    using error::error;
};

/// A file is missing, unreadable, truncated or not of the expected format.
class io_error : public std::runtime_error
{
public:
    explicit io_error(const std::string& message) : std::runtime_error("vita: " + message) {}
};

/// A computation diverged: a training loss or gradient became NaN or Inf. The message names the
/// step and the term.
class numeric_error : public std::runtime_error
{
public:
    explicit numeric_error(const std::string& message) : std::runtime_error("vita: " + message) {}
};

}  // namespace vita
