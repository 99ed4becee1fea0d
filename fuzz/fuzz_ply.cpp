// PLY reader (og/io/ply.hpp readPly): ASCII and binary little-endian headers and bodies.
#include "fuzz_common.hpp"
#include "og/io/ply.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = og::fuzz::inputFile("input.ply", data, size);
  return og::fuzz::expectInputError([&] {
    const og::PlyMesh mesh = og::readPly(file);
    og::fuzz::use(mesh);
  });
}
