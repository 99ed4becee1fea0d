// PNG reading (og/io/image_io.hpp): colour (any PNG colour type, 8/16 bit), 16-bit and 8-bit
// single-channel reads of the same file.
#include "fuzz_common.hpp"
#include "og/io/image_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = og::fuzz::inputFile("input.png", data, size);
  og::fuzz::expectInputError([&] { og::fuzz::use(og::readColorImage(file)); });
  og::fuzz::expectInputError([&] { og::fuzz::use(og::readPng16(file)); });
  og::fuzz::expectInputError([&] { og::fuzz::use(og::readPng8(file)); });
  return 0;
}
