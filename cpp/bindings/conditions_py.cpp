// Bindings for air_spec.hpp, network_spec.hpp and the noise model of scenario_spec.hpp: the
// enums and parameter structs of the real-world conditions of a scenario (wind, turbulence,
// position error, the radio, events). Enum value names are the scenario file's names.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "uavform/scenario_spec.hpp"

namespace py = pybind11;

namespace uavform::bindings {

void bind_conditions(py::module_& m) {
  py::enum_<NoiseModel>(m, "NoiseModel")
      .value("white", NoiseModel::kWhite)
      .value("gauss_markov", NoiseModel::kGaussMarkov);
  py::enum_<TurbulenceModel>(m, "TurbulenceModel")
      .value("none", TurbulenceModel::kNone)
      .value("dryden", TurbulenceModel::kDryden);
  py::enum_<TurbulenceIntensity>(m, "TurbulenceIntensity")
      .value("explicit", TurbulenceIntensity::kExplicit)
      .value("light", TurbulenceIntensity::kLight)
      .value("moderate", TurbulenceIntensity::kModerate);
  py::enum_<TurbulenceCorrelation>(m, "TurbulenceCorrelation")
      .value("independent", TurbulenceCorrelation::kIndependent)
      .value("common", TurbulenceCorrelation::kCommon)
      .value("frozen", TurbulenceCorrelation::kFrozen);
  py::enum_<LossModel>(m, "LossModel")
      .value("bernoulli", LossModel::kBernoulli)
      .value("gilbert_elliott", LossModel::kGilbertElliott);
  py::enum_<OnLoss>(m, "OnLoss").value("hold", OnLoss::kHold).value("drop", OnLoss::kDrop);
  py::enum_<Placement>(m, "Placement")
      .value("transmitted", Placement::kTransmitted)
      .value("all", Placement::kAll);
  py::enum_<EventKind>(m, "EventKind")
      .value("link_down", EventKind::kLinkDown)
      .value("link_up", EventKind::kLinkUp)
      .value("uav_lost", EventKind::kUavLost)
      .value("set_offsets", EventKind::kSetOffsets)
      .value("set_gamma", EventKind::kSetGamma);

  py::class_<NoiseSpec>(m, "NoiseSpec")
      .def(py::init<>())
      .def_readwrite("position_std", &NoiseSpec::position_std)
      .def_readwrite("velocity_std", &NoiseSpec::velocity_std)
      .def_readwrite("bias", &NoiseSpec::bias)
      .def_readwrite("model", &NoiseSpec::model)
      .def_readwrite("correlation_time", &NoiseSpec::correlation_time)
      .def_readwrite("common_fraction", &NoiseSpec::common_fraction);
  py::class_<GustSpec>(m, "GustSpec")
      .def(py::init<>())
      .def(py::init([](double start, double length, const Eigen::Vector3d& amplitude) {
             return GustSpec{start, length, amplitude};
           }),
           py::arg("start"), py::arg("length"), py::arg("amplitude"))
      .def_readwrite("start", &GustSpec::start)
      .def_readwrite("length", &GustSpec::length)
      .def_readwrite("amplitude", &GustSpec::amplitude);
  py::class_<WindSpec>(m, "WindSpec")
      .def(py::init<>())
      .def_readwrite("steady", &WindSpec::steady)
      .def_readwrite("gusts", &WindSpec::gusts);
  py::class_<TurbulenceSpec>(m, "TurbulenceSpec")
      .def(py::init<>())
      .def_readwrite("model", &TurbulenceSpec::model)
      .def_readwrite("intensity", &TurbulenceSpec::intensity)
      .def_readwrite("sigma", &TurbulenceSpec::sigma)
      .def_readwrite("length", &TurbulenceSpec::length)
      .def_readwrite("correlation", &TurbulenceSpec::correlation)
      .def_readwrite("altitude", &TurbulenceSpec::altitude)
      .def_readwrite("airspeed", &TurbulenceSpec::airspeed);
  py::class_<LinkOverride>(m, "LinkOverride")
      .def(py::init<>())
      .def(py::init([](int sender, int receiver, std::optional<double> delay,
                       std::optional<double> loss) {
             return LinkOverride{sender, receiver, delay, loss};
           }),
           py::arg("sender"), py::arg("receiver"), py::arg("delay") = py::none(),
           py::arg("loss") = py::none())
      .def_readwrite("sender", &LinkOverride::sender)
      .def_readwrite("receiver", &LinkOverride::receiver)
      .def_readwrite("delay", &LinkOverride::delay)
      .def_readwrite("loss", &LinkOverride::loss);
  py::class_<CommSpec>(m, "CommSpec")
      .def(py::init<>())
      .def_readwrite("period", &CommSpec::period)
      .def_readwrite("delay", &CommSpec::delay)
      .def_readwrite("jitter", &CommSpec::jitter)
      .def_readwrite("loss", &CommSpec::loss)
      .def_readwrite("loss_model", &CommSpec::loss_model)
      .def_readwrite("p_good_to_bad", &CommSpec::p_good_to_bad)
      .def_readwrite("p_bad_to_good", &CommSpec::p_bad_to_good)
      .def_readwrite("loss_bad", &CommSpec::loss_bad)
      .def_readwrite("range", &CommSpec::range)
      .def_readwrite("on_loss", &CommSpec::on_loss)
      .def_readwrite("max_age", &CommSpec::max_age)
      .def_readwrite("extrapolate", &CommSpec::extrapolate)
      .def_readwrite("placement", &CommSpec::placement)
      .def_readwrite("links", &CommSpec::links);
  m.def("effective_max_age", &effective_max_age, py::arg("comm"), py::arg("dt"),
        "The age [s] beyond which a receiver forgets a link: comm.max_age, or when it is None "
        "the automatic one of docs/network.md.");
  m.attr("MAX_AGE_MISS_PROBABILITY") = kMaxAgeMissProbability;
  py::class_<EventSpec>(m, "EventSpec")
      .def(py::init<>())
      .def_readwrite("time", &EventSpec::time)
      .def_readwrite("kind", &EventSpec::kind)
      .def_readwrite("edges", &EventSpec::edges)
      .def_readwrite("uav", &EventSpec::uav)
      .def_readwrite("offsets", &EventSpec::offsets)
      .def_readwrite("transition", &EventSpec::transition)
      .def_readwrite("gamma", &EventSpec::gamma);
  py::class_<EventCut>(m, "EventCut")
      .def_readonly("event", &EventCut::event)
      .def_readonly("uavs", &EventCut::uavs);
  m.def("cut_off_after_events", &cut_off_after_events, py::arg("topology"), py::arg("events"),
        py::arg("pinned"),
        "Per event after which the flying UAVs have no directed spanning tree: its index and "
        "the UAVs cut off (docs/network.md).");
}

}  // namespace uavform::bindings
