#pragma once
/// @file
/// The exception types vita throws for bad runtime input.
///
/// Every error names the argument, what was seen and what was expected, so that a message alone
/// tells the user what to fix: "vita: argument 'logits' has shape (2, 3, 8) but expected (B, K, H, W)".
///
/// The type tells a program what to do: a batch tool catches the causes that belong to one
/// image's content (`empty_traversable_error`, `degenerate_ground_plane_error`,
/// `no_valid_depth_error`) to skip that image, and stops on the others (`corrupt_file_error`, a
/// missing file, a shape that does not fit). Each cause derives from the type that was thrown
/// before it had its own, so a `catch` of the base still catches it:
///
/// ```
/// std::invalid_argument
///   vita::error                                  base of every input error; what() starts "vita: "
///     vita::shape_error                          rank or extents do not fit
///       vita::shape_mismatch_error               two arguments that must share a shape do not
///     vita::argument_error                       a value out of range or not finite
///       vita::no_valid_depth_error               no positive finite depth: no median to scale by
///       vita::degenerate_ground_plane_error      the ground points do not determine a plane
///         vita::empty_traversable_error          ... because there are none
/// std::runtime_error
///   vita::io_error                               a file is missing, unreadable or malformed
///     vita::corrupt_file_error                   its bytes are not a valid file of its format
///     vita::missing_key_error                    a checkpoint or model file lacks a needed entry
///   vita::numeric_error                          a computation diverged (NaN/Inf loss)
/// ```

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

/// Two arguments that must have the same shape do not (`check_same_shape`): a depth map and a
/// mask of different sizes, a target that does not fit its logits.
class shape_mismatch_error : public shape_error
{
public:
    using shape_error::shape_error;
};

/// An argument's value is out of range or not finite (NaN/Inf logits, negative parameters, ...).
class argument_error : public error
{
public:
    using error::error;
};

/// A depth map has no valid pixel (every value 0, negative, NaN or Inf), so its median inverse
/// depth, the scale of ViTA's median normalisation, is not positive: nothing can be labelled.
class no_valid_depth_error : public argument_error
{
public:
    using argument_error::argument_error;
};

/// The points chosen as ground (the traversable mask, or the fallback prior region) do not
/// determine a plane: fewer than 3 of valid depth, or all on one line.
class degenerate_ground_plane_error : public argument_error
{
public:
    using argument_error::argument_error;
};

/// The traversable mask (or the fallback prior region) marks no pixel of valid depth: the
/// commonest degenerate ground plane, an image with no visible ground.
class empty_traversable_error : public degenerate_ground_plane_error
{
public:
    using degenerate_ground_plane_error::degenerate_ground_plane_error;
};

/// A file is missing, unreadable, truncated or not of the expected format.
class io_error : public std::runtime_error
{
public:
    explicit io_error(const std::string& message) : std::runtime_error("vita: " + message) {}
};

/// A file was opened but its bytes are not a valid file of its format: bad magic, a malformed or
/// truncated header, truncated data, an image the decoder refuses. Retrying will not help.
class corrupt_file_error : public io_error
{
public:
    using io_error::io_error;
};

/// A checkpoint or model file is well formed but lacks an entry that is needed (a record of the
/// archive, a key of a pickled dict, a tensor of the model, the `vita_config` dict).
class missing_key_error : public io_error
{
public:
    using io_error::io_error;
};

/// A computation diverged: a training loss or gradient became NaN or Inf. The message names the
/// step and the term.
class numeric_error : public std::runtime_error
{
public:
    explicit numeric_error(const std::string& message) : std::runtime_error("vita: " + message) {}
};

}  // namespace vita
