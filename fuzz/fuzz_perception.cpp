// Per-frame perception .npz (og/perception/perception_format.hpp readPerceptionFrame): masks
// (plain or packed), scores, features, captions, caption features; without and with an
// expected frame size.
#include "fuzz_common.hpp"
#include "og/perception/perception_format.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = og::fuzz::inputFile("0.npz", data, size);
  og::fuzz::expectInputError([&] {
    const og::FrameDetections d = og::readPerceptionFrame(file);
    og::fuzz::use(d.size());
    if (!d.masks.empty()) {
      // The size it was read with must be accepted as the expected size.
      const auto again = og::readPerceptionFrame(file, d.masks[0].width(), d.masks[0].height());
      if (again.size() != d.size()) std::abort();
    }
  });
  og::fuzz::expectInputError([&] { og::fuzz::use(og::readPerceptionFrame(file, 4, 3)); });
  return 0;
}
