// Bindings for monte_carlo.hpp: batches of runs with the GIL released for the whole batch,
// a control object for cancellation and progress, results as numpy arrays (no copies).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/typing.h>

#include <memory>

#include "bindings.hpp"
#include "uavform/monte_carlo.hpp"

namespace py = pybind11;

namespace uavform::bindings {

namespace {
template <typename T>
py::array view(const T* data, std::vector<py::ssize_t> shape, const py::capsule& owner) {
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t step = sizeof(T);
  for (std::size_t k = shape.size(); k-- > 0;) {
    strides[k] = step;
    step *= shape[k];
  }
  return py::array(py::dtype::of<T>(), std::move(shape), std::move(strides), data, owner);
}
}  // namespace

void bind_monte_carlo(py::module_& m) {
  py::class_<BatchControl>(m, "BatchControl",
                           "Cancellation flag and progress counter shared with a running batch.")
      .def(py::init<>())
      .def(
          "cancel", [](BatchControl& c) { c.cancel.store(true); },
          "Ask the batch to stop before its next run (safe from any thread).")
      .def_property_readonly("cancelled", [](const BatchControl& c) { return c.cancel.load(); })
      .def_property_readonly(
          "completed", [](const BatchControl& c) { return c.completed.load(); },
          "Runs finished so far.");

  m.def(
      "run_batch",
      [](const std::vector<ScenarioSpec>& specs, std::uint64_t seed, std::uint64_t first_run,
         std::int64_t count, int workers, int series_stride,
         const py::typing::Optional<BatchControl>& control) {
        BatchOptions opt;
        opt.workers = workers;
        opt.series_stride = series_stride;
        if (!control.is_none() && !py::isinstance<BatchControl>(control)) {
          throw py::type_error("run_batch: control must be a BatchControl or None");
        }
        // The Python object (an argument of this call) keeps the control alive.
        opt.control = control.is_none() ? nullptr : control.cast<BatchControl*>();
        auto res = std::make_unique<BatchResult>();
        {
          py::gil_scoped_release release;
          *res = run_batch(specs, seed, first_run, count, opt);
        }
        BatchResult* o = res.release();
        py::capsule owner(o, [](void* p) { delete static_cast<BatchResult*>(p); });
        const auto V = static_cast<py::ssize_t>(o->variants);
        const auto R = static_cast<py::ssize_t>(o->runs);
        const auto n = static_cast<py::ssize_t>(o->n);
        py::dict d;
        d["first_run"] = o->first_run;
        d["seed"] = o->seed;
        d["completed"] = o->completed;
        d["cancelled"] = o->cancelled;
        d["status"] = view(o->status.data(), {V, R}, owner);
        d["diverged_uav"] = view(o->diverged_uav.data(), {V, R}, owner);
        d["diverged_at"] = view(o->diverged_at.data(), {V, R}, owner);
        d["settling_time"] = view(o->settling_time.data(), {V, R}, owner);
        d["steady_state_error"] = view(o->steady_state_error.data(), {V, R}, owner);
        d["peak_formation_error"] = view(o->peak_formation_error.data(), {V, R}, owner);
        d["final_formation_error"] = view(o->final_formation_error.data(), {V, R}, owner);
        d["rms_slot_error"] = view(o->rms_slot_error.data(), {V, R, n}, owner);
        if (series_stride > 0) {
          const auto T = static_cast<py::ssize_t>(o->series_time.size());
          d["series_time"] = view(o->series_time.data(), {T}, owner);
          d["formation_error_series"] = view(o->formation_error_series.data(), {V, R, T}, owner);
          d["slot_error_series"] = view(o->slot_error_series.data(), {V, R, T, n}, owner);
        }
        return d;
      },
      py::arg("specs"), py::arg("seed"), py::arg("first_run"), py::arg("count"),
      py::arg("workers") = 0, py::arg("series_stride") = 0, py::arg("control") = py::none(),
      "Runs first_run .. first_run + count - 1 of every spec on `workers` threads (0: one "
      "per hardware thread) with the GIL released; returns a dict of per-run metrics, arrays "
      "of shape (variants, count, ...). Status: 0 ok, 1 diverged, -1 not run (cancelled).");
}

}  // namespace uavform::bindings
