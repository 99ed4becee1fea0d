#include "og/perception/perception_sources.hpp"

#include "og/core/error.hpp"
#include "og/perception/perception_directory.hpp"

namespace fs = std::filesystem;

namespace og {

PerceptionRegistry& perceptionSources() {
  static PerceptionRegistry registry = [] {
    PerceptionRegistry r("perception source");
    r.add({"oracle", 0, "oracle", [](const std::string&, const PerceptionContext& c) {
             if (!c.encoder) throw InputError("the oracle perception needs a text encoder");
             return std::unique_ptr<PerceptionSource>(std::make_unique<OraclePerception>(
                 OraclePerception::fromScan(c.dataset, *c.encoder, c.oracle)));
           }});
    r.add({"folder", ':', "folder:DIR", [](const std::string& dir, const PerceptionContext&) {
             if (!fs::is_directory(dir)) throw InputError(dir, "perception folder not found");
             return std::unique_ptr<PerceptionSource>(std::make_unique<PerceptionDirectory>(dir));
           }});
    return r;
  }();
  return registry;
}

std::unique_ptr<PerceptionSource> makePerceptionSource(const std::string& spec,
                                                       const PerceptionContext& context) {
  if (spec.empty())
    throw InputError("no perception source given (this program has a folder, " +
                     perceptionSources().forms() + ", " + segmenters().forms() + ")");
  if (perceptionSources().contains(spec)) return perceptionSources().make(spec, context);
  if (isSegmenterSpec(spec))
    return std::make_unique<SegmenterPerception>(
        makeSegmenter(spec, context.segmenter.builtin, context.segmenter.threads), context.clip_image);
  return perceptionSources().make("folder:" + spec, context);
}

}  // namespace og
