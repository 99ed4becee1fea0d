#pragma once
// Staged graphs for retrieval tests: boxes with features = the text encoder's label embedding.
#include <string>
#include <vector>

#include "../graph/staged_scenes.hpp"
#include "og/graph/octree_graph.hpp"
#include "og/perception/text_encoder.hpp"

namespace og::retrieval_test {

struct StagedObject {
  std::uint32_t id;
  std::string label;
  Eigen::Vector3f lo, hi;
};

/// Node inputs whose visual and caption features are the encoder's embedding of the label.
inline std::vector<NodeInput> labelledInputs(const std::vector<StagedObject>& objects,
                                             const TextEncoder& encoder, float spacing = 0.05f) {
  std::vector<NodeInput> inputs;
  for (const auto& o : objects) {
    NodeInput in = staged::object(o.label, o.lo, o.hi, 0, 0, spacing);
    in.id = o.id;
    const FeatureMatrix f = encoder.encode({o.label});
    in.visual_feature.assign(f.row(0).begin(), f.row(0).end());
    in.caption_feature = in.visual_feature;
    inputs.push_back(std::move(in));
  }
  return inputs;
}

/// The four walls (ids 1–4, 0.1 m thick, 2.5 m tall) of a 5 × 4 m room from (0, 0) to (5, 4).
inline std::vector<StagedObject> roomWalls() {
  using V = Eigen::Vector3f;
  return {{1, "wall", V(-0.1f, -0.1f, 0), V(5.1f, 0, 2.5f)},
          {2, "wall", V(-0.1f, 4, 0), V(5.1f, 4.1f, 2.5f)},
          {3, "wall", V(-0.1f, 0, 0), V(0, 4, 2.5f)},
          {4, "wall", V(5, 0, 0), V(5.1f, 4, 2.5f)}};
}

/// A study: a desk with a chair on each side, a door, two bookshelves (one holding a book), a
/// table with a cup and a laptop, a second table, two ceiling lights (one over the desk).
/// Ids are the comments' numbers; the world frame is relations.hpp's (+x right, +y behind).
inline std::vector<StagedObject> studyObjects() {
  using V = Eigen::Vector3f;
  return {
      {1, "desk", V(0, 0, 0), V(1, 1, 0.75f)},
      {2, "chair", V(-1, 0.3f, 0), V(-0.5f, 0.8f, 0.9f)},        // left of the desk
      {3, "chair", V(1.5f, 0.3f, 0), V(2, 0.8f, 0.9f)},          // right (nearest the door)
      {4, "chair", V(0.25f, -1, 0), V(0.75f, -0.5f, 0.9f)},      // in front
      {5, "chair", V(0.25f, 1.5f, 0), V(0.75f, 2, 0.9f)},        // behind
      {6, "door", V(6, -0.05f, 0), V(6.9f, 0.05f, 2)},
      {7, "bookshelf", V(-3, 0, 0), V(-2.5f, 1, 2)},
      {8, "bookshelf", V(2.5f, 4, 0), V(3, 5, 2)},
      {9, "book", V(-2.95f, 0.1f, 1), V(-2.55f, 0.3f, 1.25f)},   // inside bookshelf 7
      {10, "book", V(0.6f, 0.6f, 0.75f), V(0.8f, 0.9f, 0.8f)},   // on the desk
      {11, "table", V(4, 0, 0), V(5, 1, 0.75f)},
      {12, "table", V(4, 2.5f, 0), V(5, 3.5f, 0.75f)},
      {13, "cup", V(4.3f, 0.4f, 0.75f), V(4.4f, 0.5f, 0.85f)},   // on table 11, by the laptop
      {14, "laptop", V(4.6f, 0.3f, 0.75f), V(4.95f, 0.6f, 0.77f)},
      {15, "cup", V(0.1f, 0.1f, 0.75f), V(0.2f, 0.2f, 0.85f)},   // on the desk
      {16, "ceiling light", V(0.4f, 0.4f, 2.3f), V(0.7f, 0.7f, 2.5f)},  // over the desk, book 10
      {17, "ceiling light", V(2.4f, 2.4f, 2.3f), V(2.6f, 2.6f, 2.5f)},
  };
}

}  // namespace og::retrieval_test
