#include "og/eval/protocol.hpp"

#include "og/core/error.hpp"

namespace og {

EvalProtocol evalProtocolFromName(const std::string& name) {
  if (name == "paper") return EvalProtocol::Paper;
  if (name == "benchmark") return EvalProtocol::Benchmark;
  throw InputError("unknown evaluation protocol '" + name + "' (paper or benchmark)");
}

std::string evalProtocolName(EvalProtocol protocol) {
  return protocol == EvalProtocol::Paper ? "paper" : "benchmark";
}

ProtocolRules protocolRules(EvalProtocol protocol) {
  if (protocol == EvalProtocol::Paper) return ProtocolRules{};
  return ProtocolRules{.unit_confidence = false,
                       .instance_temperature = false,
                       .scannet20_semantics = false,
                       .paint_in_map_order = false,
                       .agnostic_before_ifa = false,
                       .agnostic_ground_truth = "benchmark"};
}

SemanticTruth semanticTruth(const SceneGroundTruth& gt, EvalProtocol protocol,
                            const std::string& classes, const std::string& fallback) {
  const auto nyu40Table = [](const std::string& spec) {
    return spec == "scannet20" || spec == "nyu40";
  };
  if (!classes.empty()) {
    const bool nyu = nyu40Table(classes) && !gt.nyu40.empty();
    return {classTableFromSpec(classes), nyu ? gt.nyu40 : gt.semantic};
  }
  if (protocolRules(protocol).scannet20_semantics && !gt.nyu40.empty())
    return {builtinClassTable("scannet20"), gt.nyu40};
  if (!gt.classes.empty())
    return {ClassTable(gt.source + " (ground-truth classes)", gt.classes), gt.semantic};
  return {builtinClassTable(fallback), gt.semantic};
}

}  // namespace og
