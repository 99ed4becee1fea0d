// .npz reader (og/io/npz.hpp readNpz): zip local/central headers, zip64, stored and deflated
// members, then each member's .npy.
#include "fuzz_common.hpp"
#include "og/io/npz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = og::fuzz::inputFile("input.npz", data, size);
  return og::fuzz::expectInputError([&] {
    const og::NpzArchive archive = og::readNpz(file);
    for (const auto& [name, array] : archive) og::fuzz::use(array.count());
  });
}
