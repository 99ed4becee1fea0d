// .ogx parser (og/graph/ogx.hpp parseOgx, what loadOgx / OctreeGraph::load call), from memory.
// A graph that parses must serialise and parse again.
#include "fuzz_common.hpp"
#include "og/graph/ogx.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return og::fuzz::expectInputError([&] {
    const og::OctreeGraph g = og::parseOgx({data, size}, "input.ogx");
    og::fuzz::use(g.bounds());
    const og::OctreeGraph again = og::parseOgx(og::serializeOgx(g), "reserialized.ogx");
    if (again.nodes.size() != g.nodes.size() || again.edges.size() != g.edges.size()) std::abort();
  });
}
