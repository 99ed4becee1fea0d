#pragma once
// The study scene of the retrieval tests (17 boxes, hash-512 features) served by a SceneService.
#include <nlohmann/json.hpp>

#include "../query/retrieval_scenes.hpp"
#include "og/graph/octree_graph.hpp"
#include "og/perception/hash_text_encoder.hpp"
#include "og/server/scene_service.hpp"

namespace og::server_test {

/// The study graph, as the query CLI tests build it.
inline OctreeGraph studyGraph() {
  HashTextEncoder encoder;
  OctreeGraph g = buildOctreeGraph(retrieval_test::labelledInputs(retrieval_test::studyObjects(), encoder));
  g.metadata = R"({"encoder": "hash-512"})";
  return g;
}

/// One service of the study graph per test process.
inline const SceneService& studyService() {
  static const SceneService service = [] {
    SceneOptions o;
    o.name = "study";
    return SceneService(studyGraph(), o);
  }();
  return service;
}

/// The JSON without the keys that differ between runs (timings).
inline nlohmann::json withoutTimes(nlohmann::json j) {
  j.erase("time_ms");
  return j;
}

}  // namespace og::server_test
