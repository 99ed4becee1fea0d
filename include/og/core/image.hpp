#pragma once
// Row-major images of one pixel type.
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

namespace og {

/// One 8-bit RGB pixel.
struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb8&, const Rgb8&) = default;
};

/// A width × height image of T, row-major, pixel (x, y) at index y·width + x.
template <class T>
class Image {
 public:
  Image() = default;
  Image(int width, int height, T fill = T{})
      : width_(width), height_(height), pixels_(static_cast<std::size_t>(width) * height, fill) {}
  /// Takes the pixels, row-major; throws std::invalid_argument unless there are width × height.
  Image(int width, int height, std::vector<T> pixels)
      : width_(width), height_(height), pixels_(std::move(pixels)) {
    if (width < 0 || height < 0 ||
        pixels_.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height))
      throw std::invalid_argument("Image: pixel count does not match width × height");
  }

  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  bool empty() const noexcept { return pixels_.empty(); }
  std::size_t size() const noexcept { return pixels_.size(); }
  bool contains(int x, int y) const noexcept {
    return x >= 0 && y >= 0 && x < width_ && y < height_;
  }
  T& operator()(int x, int y) { return pixels_[index(x, y)]; }
  const T& operator()(int x, int y) const { return pixels_[index(x, y)]; }
  T* data() noexcept { return pixels_.data(); }
  const T* data() const noexcept { return pixels_.data(); }
  std::span<T> pixels() noexcept { return pixels_; }
  std::span<const T> pixels() const noexcept { return pixels_; }
  friend bool operator==(const Image&, const Image&) = default;

 private:
  std::size_t index(int x, int y) const noexcept {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(x);
  }
  int width_ = 0, height_ = 0;
  std::vector<T> pixels_;
};

using ColorImage = Image<Rgb8>;
/// Depth in metres; 0 means no measurement.
using DepthImage = Image<float>;
using GrayImage = Image<std::uint8_t>;
/// A binary mask: 1 inside, 0 outside.
using MaskImage = Image<std::uint8_t>;
using LabelImage16 = Image<std::uint16_t>;
using LabelImage = Image<std::uint32_t>;

/// Nearest-neighbour resize (depth, labels, masks: never invents values).
template <class T>
Image<T> resizeNearest(const Image<T>& src, int width, int height) {
  Image<T> out(width, height);
  for (int y = 0; y < height; ++y) {
    const int sy = static_cast<int>((static_cast<long long>(y) * src.height()) / height);
    for (int x = 0; x < width; ++x) {
      const int sx = static_cast<int>((static_cast<long long>(x) * src.width()) / width);
      out(x, y) = src(sx, sy);
    }
  }
  return out;
}

/// Bilinear resize of a colour image (pixel-centre aligned, as OpenCV's INTER_LINEAR).
ColorImage resizeBilinear(const ColorImage& src, int width, int height);

}  // namespace og
