// JSON configuration files (og/core/config.hpp loadJsonFile + loadConfig<T>): the first byte
// picks the config read from the rest, which is written to a .json file.
#include "fuzz_common.hpp"
#include "og/core/config.hpp"
#include "og/graph/floor_layer.hpp"
#include "og/graph/octree_graph.hpp"
#include "og/mapping/mapping_config.hpp"
#include "og/planning/planner_config.hpp"
#include "og/eval/planning_protocol.hpp"
#include "og/query/llm_config.hpp"
#include "og/query/parser.hpp"
#include "og/query/retrieval.hpp"

namespace {

template <class T>
void roundTrip(const nlohmann::json& j, const std::string& where) {
  const T config = og::loadConfig<T>(j, where);
  // What was accepted must be written and accepted again.
  og::fuzz::use(og::loadConfig<T>(og::toJson(config), where + " (rewritten)"));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const auto file = og::fuzz::inputFile("config.json", data + 1, size - 1);
  const std::string where = file.string();
  return og::fuzz::expectInputError([&] {
    const nlohmann::json j = og::loadJsonFile(file);
    switch (data[0] % 10) {
      case 0: {
        const og::MappingConfig c = og::mappingConfigFromJson(j, where);
        og::fuzz::use(og::loadConfig<og::MappingConfig>(og::toJson(c), where + " (rewritten)"));
        break;
      }
      case 1: roundTrip<og::PlanningProtocolConfig>(j, where); break;
      case 2: roundTrip<og::RetrievalConfig>(j, where); break;
      case 3: roundTrip<og::PlannerConfig>(j, where); break;
      case 4: roundTrip<og::LlmConfig>(j, where); break;
      case 5: roundTrip<og::ParserConfig>(j, where); break;
      case 6: roundTrip<og::GraphConfig>(j, where); break;
      case 7: roundTrip<og::FloorLayerConfig>(j, where); break;
      case 8: og::fuzz::use(og::groundTruthSpaceFromJson(j, where)); break;
      case 9: og::fuzz::use(og::freeVolumeFromJson(j, where)); break;
    }
  });
}
