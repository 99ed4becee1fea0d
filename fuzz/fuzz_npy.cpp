// .npy parser (og/io/npy.hpp parseNpy), from memory; a parsed array is converted and rewritten.
#include "fuzz_common.hpp"
#include "og/io/npy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data), size);
  return og::fuzz::expectInputError([&] {
    const og::NpyArray a = og::parseNpy(bytes, "input.npy");
    if (a.dtype == og::DType::Unicode) {
      og::fuzz::use(a.asStrings());
    } else {
      og::fuzz::use(a.as<double>());
      og::fuzz::use(a.as<std::int64_t>());
    }
    // What was read must serialise and read back.
    const og::NpyArray b = og::parseNpy(og::serializeNpy(a), "reserialized.npy");
    if (b.shape != a.shape || b.dtype != a.dtype) std::abort();
  });
}
