// JPEG reading (og/io/image_io.hpp readColorImage, chosen by the file's signature).
#include "fuzz_common.hpp"
#include "og/io/image_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = og::fuzz::inputFile("input.jpg", data, size);
  return og::fuzz::expectInputError([&] { og::fuzz::use(og::readColorImage(file)); });
}
