// vita's error hierarchy (include/vita/core/error.hpp) as one Python exception tree under vita.Error.
#include "bindings.hpp"

#include <vita/core/error.hpp>

#include <exception>

namespace vita_python {

namespace {

/// The Python classes, created once and kept for the life of the interpreter (never destroyed:
/// the translator may run during shutdown).
struct error_classes
{
    py::object root, input, shape, shape_mismatch, argument, no_valid_depth, degenerate_ground_plane,
        empty_traversable, io, corrupt_file, missing_key, numeric;
};

error_classes* classes = nullptr;

py::object make_class(py::module_& m, const char* name, py::tuple bases, const char* doc)
{
    py::dict namespace_;
    namespace_["__doc__"] = doc;
    namespace_["__module__"] = "vita";
    py::object cls = py::reinterpret_borrow<py::object>(reinterpret_cast<PyObject*>(&PyType_Type))(name, bases, namespace_);
    m.attr(name) = cls;
    return cls;
}

py::object builtin(PyObject* type) { return py::reinterpret_borrow<py::object>(type); }

void raise(const py::object& cls, const std::exception& e) { PyErr_SetString(cls.ptr(), e.what()); }

}  // namespace

void bind_errors(py::module_& m)
{
    auto* c = new error_classes;
    c->root = make_class(m, "Error", py::make_tuple(builtin(PyExc_Exception)), "The base of every error vita raises.");
    c->input = make_class(m, "InputError", py::make_tuple(c->root, builtin(PyExc_ValueError)),
                          "vita::error: bad input (a shape or argument); also a ValueError.");
    c->shape = make_class(m, "ShapeError", py::make_tuple(c->input), "vita::shape_error: rank or extents do not fit.");
    c->shape_mismatch = make_class(m, "ShapeMismatchError", py::make_tuple(c->shape),
                                   "vita::shape_mismatch_error: two arguments that must share a shape do not.");
    c->argument = make_class(m, "ArgumentError", py::make_tuple(c->input),
                             "vita::argument_error: a value out of range or not finite.");
    c->no_valid_depth = make_class(m, "NoValidDepthError", py::make_tuple(c->argument),
                                   "vita::no_valid_depth_error: no positive finite depth.");
    c->degenerate_ground_plane =
        make_class(m, "DegenerateGroundPlaneError", py::make_tuple(c->argument),
                   "vita::degenerate_ground_plane_error: the ground points are fewer than 3 or collinear.");
    c->empty_traversable = make_class(m, "EmptyTraversableError", py::make_tuple(c->degenerate_ground_plane),
                                      "vita::empty_traversable_error: the mask marks no pixel of valid depth.");
    c->io = make_class(m, "IoError", py::make_tuple(c->root, builtin(PyExc_OSError)),
                       "vita::io_error: a file is missing, unreadable or unwritable; also an OSError.");
    c->corrupt_file = make_class(m, "CorruptFileError", py::make_tuple(c->io),
                                 "vita::corrupt_file_error: the bytes are not a valid file of their format.");
    c->missing_key = make_class(m, "MissingKeyError", py::make_tuple(c->io),
                                "vita::missing_key_error: a checkpoint lacks a record or key.");
    c->numeric = make_class(m, "NumericError", py::make_tuple(c->root, builtin(PyExc_ArithmeticError)),
                            "vita::numeric_error: a loss or gradient became NaN or Inf; also an ArithmeticError.");
    classes = c;

    // Most derived first; the message is the C++ what(), unchanged.
    py::register_exception_translator([](std::exception_ptr p) {
        if (!p)
            return;
        try {
            std::rethrow_exception(p);
        } catch (const vita::shape_mismatch_error& e) {
            raise(classes->shape_mismatch, e);
        } catch (const vita::shape_error& e) {
            raise(classes->shape, e);
        } catch (const vita::no_valid_depth_error& e) {
            raise(classes->no_valid_depth, e);
        } catch (const vita::empty_traversable_error& e) {
            raise(classes->empty_traversable, e);
        } catch (const vita::degenerate_ground_plane_error& e) {
            raise(classes->degenerate_ground_plane, e);
        } catch (const vita::argument_error& e) {
            raise(classes->argument, e);
        } catch (const vita::error& e) {
            raise(classes->input, e);
        } catch (const vita::corrupt_file_error& e) {
            raise(classes->corrupt_file, e);
        } catch (const vita::missing_key_error& e) {
            raise(classes->missing_key, e);
        } catch (const vita::io_error& e) {
            raise(classes->io, e);
        } catch (const vita::numeric_error& e) {
            raise(classes->numeric, e);
        }
    });
}

}  // namespace vita_python
