// File-format throughput: PNG16 / JPEG decode of the livingroom1 frames, NPZ of a mask stack,
// and the inflate and PNG decoders side by side (zlib / libpng against libdeflate / ours).
#include <benchmark/benchmark.h>
#include <libdeflate.h>
#include <png.h>
#include <unistd.h>
#include <zlib.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <vector>

#include "og/core/resources.hpp"
#include "og/io/image_io.hpp"
#include "og/io/npz.hpp"

namespace fs = std::filesystem;

namespace {

// As the CLI does: large buffers reused rather than page-faulted anew per call.
const bool kReuse = og::reuseLargeAllocations();

fs::path dataDir() {
  if (const char* env = std::getenv("OG_DATA_DIR")) return env;
  return OG_DATA_DIR;
}

void BM_Png16Decode(benchmark::State& state) {
  const fs::path file = dataDir() / "livingroom1-micro/depth/00000.png";
  if (!fs::exists(file)) return state.SkipWithError("shared data not found");
  for (auto _ : state) benchmark::DoNotOptimize(og::readPng16(file));
  state.SetBytesProcessed(state.iterations() * 640 * 480 * 2);
}
BENCHMARK(BM_Png16Decode)->Unit(benchmark::kMillisecond);

// The same file through libpng alone (its simplified API), for the ratio to BM_Png16Decode.
void BM_Png16DecodeLibpng(benchmark::State& state) {
  const fs::path file = dataDir() / "livingroom1-micro/depth/00000.png";
  if (!fs::exists(file)) return state.SkipWithError("shared data not found");
  std::ifstream in(file, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
  std::vector<std::uint16_t> pixels;
  for (auto _ : state) {
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_memory(&image, bytes.data(), bytes.size()))
      return state.SkipWithError("libpng cannot read the file");
    image.format = PNG_FORMAT_LINEAR_Y;
    pixels.resize(PNG_IMAGE_SIZE(image) / 2);
    if (!png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr))
      return state.SkipWithError("libpng decode failed");
    benchmark::DoNotOptimize(pixels.data());
  }
  state.SetBytesProcessed(state.iterations() * 640 * 480 * 2);
}
BENCHMARK(BM_Png16DecodeLibpng)->Unit(benchmark::kMillisecond);

void BM_JpegDecode(benchmark::State& state) {
  const fs::path file = dataDir() / "livingroom1-micro/color/00000.jpg";
  if (!fs::exists(file)) return state.SkipWithError("shared data not found");
  for (auto _ : state) benchmark::DoNotOptimize(og::readColorImage(file));
  state.SetBytesProcessed(state.iterations() * 640 * 480 * 3);
}
BENCHMARK(BM_JpegDecode)->Unit(benchmark::kMillisecond);

/// A (12, 480, 640) bool stack of blob-shaped masks, as a perception frame has.
og::NpyArray maskStack() {
  og::NpyArray a;
  a.dtype = og::DType::Bool;
  a.item_size = 1;
  a.shape = {12, 480, 640};
  a.data.assign(12 * 480 * 640, std::byte{0});
  std::mt19937 rng(1);
  for (std::size_t m = 0; m < 12; ++m) {
    const int cx = static_cast<int>(rng() % 640), cy = static_cast<int>(rng() % 480);
    const int r = 30 + static_cast<int>(rng() % 120);
    for (int y = 0; y < 480; ++y)
      for (int x = 0; x < 640; ++x)
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) < r * r)
          a.data[(m * 480 + static_cast<std::size_t>(y)) * 640 + static_cast<std::size_t>(x)] =
              std::byte{1};
  }
  return a;
}

const fs::path& scratch() {
  static const fs::path p =
      fs::temp_directory_path() / ("og-bench-io-" + std::to_string(::getpid()) + ".npz");
  return p;
}

void BM_NpzWriteMasks(benchmark::State& state) {
  const og::NpzArchive z{{"masks", maskStack()}};
  for (auto _ : state) og::writeNpz(scratch(), z, true);
  state.SetBytesProcessed(state.iterations() * 12 * 480 * 640);
  state.counters["file_KiB"] = static_cast<double>(fs::file_size(scratch())) / 1024.0;
  fs::remove(scratch());
}
BENCHMARK(BM_NpzWriteMasks)->Unit(benchmark::kMillisecond);

void BM_NpzReadMasks(benchmark::State& state) {
  og::writeNpz(scratch(), {{"masks", maskStack()}}, true);
  for (auto _ : state) benchmark::DoNotOptimize(og::readNpz(scratch()));
  state.SetBytesProcessed(state.iterations() * 12 * 480 * 640);
  fs::remove(scratch());
}
BENCHMARK(BM_NpzReadMasks)->Unit(benchmark::kMillisecond);

/// The mask stack raw-deflated as np.savez_compressed stores it (zlib level 6).
std::vector<unsigned char> deflatedMasks(std::size_t& size) {
  const og::NpyArray a = maskStack();
  size = a.data.size();
  z_stream zs{};
  deflateInit2(&zs, Z_DEFAULT_COMPRESSION, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY);
  std::vector<unsigned char> out(deflateBound(&zs, static_cast<uLong>(size)));
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(a.data.data()));
  zs.avail_in = static_cast<uInt>(size);
  zs.next_out = out.data();
  zs.avail_out = static_cast<uInt>(out.size());
  deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

void BM_InflateMasksZlib(benchmark::State& state) {
  std::size_t size = 0;
  const auto z = deflatedMasks(size);
  std::vector<unsigned char> out(size);
  for (auto _ : state) {
    z_stream zs{};
    inflateInit2(&zs, -15);
    zs.next_in = const_cast<unsigned char*>(z.data());
    zs.avail_in = static_cast<uInt>(z.size());
    zs.next_out = out.data();
    zs.avail_out = static_cast<uInt>(out.size());
    if (inflate(&zs, Z_FINISH) != Z_STREAM_END) return state.SkipWithError("zlib inflate failed");
    inflateEnd(&zs);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(size));
}
BENCHMARK(BM_InflateMasksZlib)->Unit(benchmark::kMillisecond);

void BM_InflateMasksLibdeflate(benchmark::State& state) {
  std::size_t size = 0;
  const auto z = deflatedMasks(size);
  std::vector<unsigned char> out(size);
  libdeflate_decompressor* d = libdeflate_alloc_decompressor();
  for (auto _ : state) {
    if (libdeflate_deflate_decompress(d, z.data(), z.size(), out.data(), out.size(), nullptr) !=
        LIBDEFLATE_SUCCESS)
      return state.SkipWithError("libdeflate failed");
    benchmark::DoNotOptimize(out.data());
  }
  libdeflate_free_decompressor(d);
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(size));
}
BENCHMARK(BM_InflateMasksLibdeflate)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
