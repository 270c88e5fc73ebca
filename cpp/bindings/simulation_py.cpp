// Bindings for simulation.hpp: one run, at once or step by step.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <string>

#include "bindings.hpp"
#include "uavform/guidance_law.hpp"
#include "uavform/noise.hpp"
#include "uavform/simulation.hpp"

namespace py = pybind11;

namespace uavform::bindings {

namespace {
// Numpy views of the run's buffers, kept alive by a capsule that owns the output: the
// arrays are handed over without a copy.
py::array view(const double* data, std::vector<py::ssize_t> shape, const py::capsule& owner) {
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t step = sizeof(double);
  for (std::size_t k = shape.size(); k-- > 0;) {
    strides[k] = step;
    step *= shape[k];
  }
  return py::array(py::dtype::of<double>(), std::move(shape), std::move(strides), data, owner);
}

// The output as a dict of numpy views and metrics; the dict's arrays own `o`.
py::dict output_dict(std::unique_ptr<SimulationOutput> owned) {
  SimulationOutput* o = owned.release();
  py::capsule owner(o, [](void* p) { delete static_cast<SimulationOutput*>(p); });
  const auto N = static_cast<py::ssize_t>(o->records);
  // The per-UAV series' rows: records [first, N) (first > 0 only in a streamed run).
  const auto R = static_cast<py::ssize_t>(o->records - o->first);
  const auto n = static_cast<py::ssize_t>(o->n);
  py::dict d;
  d["first"] = static_cast<py::ssize_t>(o->first);
  d["time"] = view(o->time.data(), {N}, owner);
  d["position"] = view(o->position.data(), {R, n, 3}, owner);
  d["cross_coupled_error"] = view(o->cross_coupled.data(), {R, n, 3}, owner);
  d["airspeed"] = view(o->airspeed.data(), {R, n}, owner);
  d["flight_path_angle"] = view(o->flight_path_angle.data(), {R, n}, owner);
  d["course"] = view(o->course.data(), {R, n}, owner);
  d["pitch"] = view(o->pitch.data(), {R, n}, owner);
  d["heading"] = view(o->heading.data(), {R, n}, owner);
  d["bank"] = view(o->bank.data(), {R, n}, owner);
  d["slot_error"] = view(o->slot_error.data(), {R, n}, owner);
  d["formation_error"] = view(o->formation_error.data(), {N}, owner);
  d["min_separation"] = view(o->min_separation.data(), {N}, owner);
  d["closest_pair"] = view(o->closest_pair.data(), {N, 2}, owner);
  d["leader_position"] = o->leader_position.size() == 0
                             ? py::object(py::none())
                             : py::object(view(o->leader_position.data(), {N, 3}, owner));
  // The series of features that are off are None.
  const auto optional = [&](const SimulationOutput::Series& s, py::ssize_t per_uav) {
    if (s.size() == 0) return py::object(py::none());
    if (per_uav == 1) return py::object(view(s.data(), {R, n}, owner));
    return py::object(view(s.data(), {R, n, per_uav}, owner));
  };
  d["wind"] = optional(o->wind, 3);
  d["ground_speed"] = optional(o->ground_speed, 1);
  d["active"] = optional(o->active, 1);
  d["message_age"] = optional(o->message_age, 1);
  if (o->links.sender.empty()) {
    d["link_stats"] = py::none();
  } else {
    const SimulationOutput::LinkStats& l = o->links;
    py::dict ls;
    ls["sender"] = py::array(py::cast(l.sender));
    ls["receiver"] = py::array(py::cast(l.receiver));
    ls["sent"] = py::array(py::cast(l.sent));
    ls["delivered"] = py::array(py::cast(l.delivered));
    ls["lost"] = py::array(py::cast(l.lost));
    ls["mean_age"] = py::array(py::cast(l.mean_age));
    ls["max_age"] = py::array(py::cast(l.max_age));
    d["link_stats"] = ls;
  }
  d["diverged"] = o->diverged;
  d["diverged_at"] = o->diverged ? py::object(py::float_(o->diverged_at)) : py::none();
  d["diverged_uav"] = o->diverged ? py::object(py::int_(o->diverged_uav)) : py::none();
  d["reason"] = o->reason;
  d["settling_time"] = o->settling_time ? py::object(py::float_(*o->settling_time)) : py::none();
  d["steady_state_error"] = o->steady_state_error;
  return d;
}

// A streamed run's chunk (SimulationOutput, "Streamed output" in simulation.hpp) as a dict
// of copies of its records only: the per-UAV rows and the fleet's series of records
// [first, records), with "first" the chunk's first record.
py::dict chunk_dict(const SimulationOutput& o) {
  auto c = std::make_unique<SimulationOutput>();
  const Eigen::Index rows = o.records - o.first;
  c->n = o.n;
  c->records = rows;
  c->time = o.time.segment(o.first, rows);
  c->formation_error = o.formation_error.segment(o.first, rows);
  c->min_separation = o.min_separation.segment(o.first, rows);
  c->closest_pair = o.closest_pair.middleRows(o.first, rows);
  if (o.leader_position.size() != 0)
    c->leader_position = o.leader_position.middleRows(o.first, rows);
  for (auto series : SimulationOutput::kPerUavSeries) {
    if ((o.*series).size() != 0) c.get()->*series = (o.*series).topRows(rows);
  }
  c->links = o.links;
  const Eigen::Index first = o.first;
  py::dict d = output_dict(std::move(c));
  d["first"] = static_cast<py::ssize_t>(first);
  return d;
}

// The fleet's state now as numpy arrays (copies): (n, 3) positions and velocities, (n)
// flight variables.
py::dict state_dict(const FleetState& s) {
  py::dict d;
  d["position"] = Eigen::MatrixX3d(s.position.transpose());
  d["velocity"] = Eigen::MatrixX3d(s.velocity.transpose());
  d["airspeed"] = s.airspeed;
  d["flight_path_angle"] = s.flight_path_angle;
  d["course"] = s.course;
  d["heading"] = s.heading;
  d["pitch"] = s.pitch;
  d["bank"] = s.bank;
  return d;
}
// Copies of a (3, k) block as a (k, 3) array and of a vector.
py::array_t<double> rows(const Eigen::Matrix3Xd& x) {
  py::array_t<double> a({static_cast<py::ssize_t>(x.cols()), py::ssize_t{3}});
  std::copy(x.data(), x.data() + x.size(), a.mutable_data());
  return a;
}
template <class T>
py::array_t<T> copy_of(const T* data, std::size_t size) {
  py::array_t<T> a(static_cast<py::ssize_t>(size));
  std::copy(data, data + size, a.mutable_data());
  return a;
}
py::array bools(const std::vector<std::uint8_t>& v) {
  return copy_of(v.data(), v.size()).attr("astype")("bool");
}

// What a guidance law sees (guidance_law.hpp) as a dict of numpy copies: (n, 3) and (m, 3)
// arrays, the links in compressed sparse rows.
py::dict observation_dict(const GuidanceObservation& o) {
  py::dict d;
  d["time"] = o.time;
  d["step"] = o.step;
  d["gamma"] = o.gamma;
  d["position"] = rows(o.position);
  d["velocity"] = rows(o.velocity);
  d["offsets"] = rows(o.offsets);
  d["offset_velocity"] = rows(o.offset_velocity);
  d["offset_acceleration"] = rows(o.offset_acceleration);
  d["indptr"] = copy_of(o.indptr.data(), o.indptr.size());
  d["indices"] = copy_of(o.indices.data(), o.indices.size());
  d["weights"] = copy_of(o.weights.data(), static_cast<std::size_t>(o.weights.size()));
  d["received_position"] = rows(o.received_position);
  d["received_velocity"] = rows(o.received_velocity);
  d["received_offsets"] = rows(o.received_offsets);
  d["received_offset_velocity"] = rows(o.received_offset_velocity);
  d["age"] = copy_of(o.age.data(), static_cast<std::size_t>(o.age.size()));
  d["active"] = bools(o.active);
  d["alive"] = bools(o.alive);
  d["sync_acceleration"] = rows(o.sync_acceleration);
  d["avoidance"] = rows(o.avoidance);
  if (o.leader) {
    d["leader_position"] = Eigen::Vector3d(o.leader_position);
    d["leader_velocity"] = Eigen::Vector3d(o.leader_velocity);
    d["leader_acceleration"] = Eigen::Vector3d(o.leader_acceleration);
    d["leader_weights"] = Eigen::VectorXd(o.leader_weights);
  } else {
    for (const char* k :
         {"leader_position", "leader_velocity", "leader_acceleration", "leader_weights"}) {
      d[k] = py::none();
    }
  }
  d["leader_feedforward"] = o.leader_feedforward;
  return d;
}

// A Python callable as the run's guidance law: called with the observation's dict, it
// returns the (n, 3) accelerations (uavform.guidance checks them before they come here).
class PythonLaw final : public GuidanceLaw {
 public:
  explicit PythonLaw(py::function f) : f_(std::move(f)) {}
  PythonLaw(const PythonLaw&) = delete;
  PythonLaw& operator=(const PythonLaw&) = delete;
  PythonLaw(PythonLaw&&) = delete;
  PythonLaw& operator=(PythonLaw&&) = delete;
  ~PythonLaw() override {
    py::gil_scoped_acquire hold;
    f_ = py::function();
  }
  void command(const GuidanceObservation& o, Eigen::Ref<Eigen::Matrix3Xd> a) override {
    py::gil_scoped_acquire hold;
    const py::object out = f_(observation_dict(o));
    const auto arr = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(out);
    if (!arr || arr.ndim() != 2 || arr.shape(0) != o.n || arr.shape(1) != 3) {
      throw std::invalid_argument("guidance law: its output at step " + std::to_string(o.step) +
                                  " is not an (n, 3) = (" + std::to_string(o.n) +
                                  ", 3) array of accelerations");
    }
    std::copy(arr.data(), arr.data() + 3 * static_cast<py::ssize_t>(o.n), a.data());
  }

 private:
  py::function f_;
};

}  // namespace

void bind_simulator(py::module_& m) {
  m.def(
      "simulate",
      [](const ScenarioSpec& s, std::uint64_t seed, std::uint64_t run,
         std::optional<std::uint64_t> max_output_bytes, int threads) {
        auto o = std::make_unique<SimulationOutput>();
        {
          py::gil_scoped_release release;
          *o = simulate(s, seed, run, max_output_bytes, threads);
        }
        return output_dict(std::move(o));
      },
      py::arg("spec"), py::arg("seed") = 0, py::arg("run") = 0,
      py::arg("max_output_bytes") = py::none(), py::arg("threads") = 1,
      "Run one simulation (GIL released); returns a dict of arrays and metrics.");
  m.def("output_bytes", &output_bytes, py::arg("spec"),
        "Bytes of the recorded series of one run of `spec`.");
  m.def("available_memory_bytes", &available_memory_bytes,
        "Memory the system can still hand out (MemAvailable).");
  py::class_<Simulation>(m, "Simulation", "One run that steps (GIL released inside a step).")
      .def(py::init([](const ScenarioSpec& s, std::uint64_t seed, std::uint64_t run,
                       std::optional<std::uint64_t> max_output_bytes, int threads,
                       std::int64_t stream_records, std::optional<py::function> sink) {
             OutputStream stream;
             if (!sink && stream_records != 0) {
               throw std::invalid_argument("stream_records: a streamed run needs a sink");
             }
             if (sink) {
               stream.records = stream_records;
               // Released, wherever the run ends, with the GIL held.
               std::shared_ptr<py::function> f(new py::function(std::move(*sink)),
                                               [](py::function* p) {
                                                 py::gil_scoped_acquire hold;
                                                 delete p;
                                               });
               // The chunk (its records only) as a dict of copies, made with the GIL held
               // (the loop runs without it).
               stream.sink = [f](const SimulationOutput& o) {
                 py::gil_scoped_acquire hold;
                 (*f)(chunk_dict(o));
               };
             }
             py::gil_scoped_release release;
             return std::make_unique<Simulation>(make_simulation_model(s), seed, run,
                                                 max_output_bytes, threads, std::move(stream));
           }),
           py::arg("spec"), py::arg("seed") = 0, py::arg("run") = 0,
           py::arg("max_output_bytes") = py::none(), py::arg("threads") = 1,
           py::arg("stream_records") = 0, py::arg("sink") = py::none(),
           "With `sink`, the run streams: sink(chunk) gets the output (a dict as take_result's) "
           "whenever its per-UAV series hold `stream_records` records and another is due.")
      .def_property_readonly("threads", &Simulation::threads)
      .def(
          "set_guidance",
          [](Simulation& sim, std::optional<py::function> law) {
            sim.set_guidance(law ? std::make_shared<PythonLaw>(std::move(*law)) : nullptr);
          },
          py::arg("law"),
          "Fly law(observation dict) -> (n, 3) accelerations in place of the built-in "
          "guidance from the next step on; None: the built-in law.")
      .def(
          "observation", [](Simulation& sim) { return observation_dict(sim.observation()); },
          "What a guidance law sees now (copies).")
      .def(
          "fly_consensus_law",
          [](Simulation& sim) { sim.set_guidance(std::make_shared<ConsensusLaw>()); },
          "Fly the C++ ConsensusLaw (the paper's law on the observation) from outside the loop.")
      .def(
          "reset",
          [](Simulation& sim, const ScenarioSpec& s, std::uint64_t seed, std::uint64_t run,
             std::optional<std::uint64_t> max_output_bytes) {
            py::gil_scoped_release release;
            sim.reset(make_simulation_model(s), seed, run, max_output_bytes);
          },
          py::arg("spec"), py::arg("seed") = 0, py::arg("run") = 0,
          py::arg("max_output_bytes") = py::none(),
          "Start again as run `run` of `seed` on `spec`, reusing the workspace (the UAVs, the "
          "messages, the thread team; the output buffers when they were not taken).")
      .def(
          "step",
          [](Simulation& sim, std::int64_t k) {
            py::gil_scoped_release release;
            return sim.step(k);
          },
          py::arg("k") = 1, "Advance k steps; False once the run has finished.")
      .def(
          "run",
          [](Simulation& sim) {
            py::gil_scoped_release release;
            sim.run();
          },
          "Step to the end.")
      .def_property_readonly("time", &Simulation::time)
      .def_property_readonly("steps_done", &Simulation::steps_done)
      .def_property_readonly("total_steps", &Simulation::total_steps)
      .def_property_readonly("finished", &Simulation::finished)
      .def(
          "state", [](const Simulation& sim) { return state_dict(sim.state()); },
          "The fleet's state now (copies).")
      .def(
          "result",
          [](const Simulation& sim) {
            return output_dict(std::make_unique<SimulationOutput>(sim.result()));
          },
          "A copy of what has been recorded so far.")
      .def(
          "take_result",
          [](Simulation& sim) {
            return output_dict(std::make_unique<SimulationOutput>(sim.take_result()));
          },
          "The output itself (no copy); ends the run.");
  m.def("estimator_gains", &estimator_gains, py::arg("pole1"), py::arg("pole2"));
  m.def(
      "stream_normals",
      [](std::uint64_t seed, std::uint64_t run, std::uint64_t uav, int count) {
        NormalStream s(stream_key(seed, run, uav));
        Eigen::VectorXd v(count);
        for (int i = 0; i < count; ++i) v[i] = s.normal();
        return v;
      },
      py::arg("seed"), py::arg("run"), py::arg("uav"), py::arg("count"),
      "The first `count` normals of the noise stream of (seed, run, uav).");
}

}  // namespace uavform::bindings
