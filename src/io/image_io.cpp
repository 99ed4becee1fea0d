#include "og/io/image_io.hpp"

// libpng and libjpeg report errors by longjmp. Every function below that calls setjmp holds
// only trivially destructible locals, so a longjmp never skips a C++ destructor; buffers are
// owned by the callers, which turn a failure into InputError.
#include <jerror.h>
#include <jpeglib.h>
#include <libdeflate.h>
#include <png.h>

#include <csetjmp>
#include <cstdint>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "og/core/error.hpp"
#include "og/io/file_bytes.hpp"
#include "og/io/atomic_output.hpp"
#include "inflate.hpp"

namespace fs = std::filesystem;

namespace og {

static_assert(sizeof(Rgb8) == 3, "Rgb8 must be packed RGB");

namespace {

constexpr std::size_t kMaxPixels = std::size_t{1} << 28;
/// Deflate expands at most 1032:1, so PNG pixel data larger than this many times the file
/// cannot be in it: a header that declares more is corrupt (checked before allocating).
constexpr std::size_t kMaxDeflateRatio = 1032;
/// A Huffman-coded JPEG spends at least one bit per 8×8 block, 512 pixels per byte; twice that
/// (and any image up to kSmallJpegPixels) is accepted, a larger size claimed by a smaller file is
/// a corrupt header, rejected before the image is allocated.
constexpr std::size_t kMaxJpegPixelsPerByte = 1024;
constexpr std::size_t kSmallJpegPixels = std::size_t{1} << 20;

void writeBytes(const fs::path& file, const unsigned char* data, std::size_t size) {
  writeFileAtomic(file, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  });
}

bool isPng(const std::vector<unsigned char>& b) {
  static constexpr unsigned char kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return b.size() >= 8 && std::memcmp(b.data(), kSig, 8) == 0;
}
bool isJpeg(const std::vector<unsigned char>& b) {
  return b.size() >= 3 && b[0] == 0xff && b[1] == 0xd8 && b[2] == 0xff;
}

// ---------------------------------------------------------------------------------------------
// PNG decoding

struct PngContext {
  const unsigned char* data = nullptr;
  std::size_t size = 0, pos = 0;
  char message[256] = {};
};

void pngError(png_structp png, png_const_charp msg) {
  auto* ctx = static_cast<PngContext*>(png_get_error_ptr(png));
  std::snprintf(ctx->message, sizeof ctx->message, "%s", msg ? msg : "libpng error");
  png_longjmp(png, 1);
}
void pngWarning(png_structp, png_const_charp) {}

void pngRead(png_structp png, png_bytep out, std::size_t n) {
  auto* ctx = static_cast<PngContext*>(png_get_io_ptr(png));
  if (ctx->size - ctx->pos < n) png_error(png, "truncated file");
  std::memcpy(out, ctx->data + ctx->pos, n);
  ctx->pos += n;
}

struct PngHeader {
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, color_type = 0;
};

enum class PngTarget { Rgb8, Gray8, Gray16 };

bool pngReadHeader(png_structp png, png_infop info, PngHeader* h) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_read_fn(png, png_get_error_ptr(png), pngRead);
  png_read_info(png, info);
  int interlace = 0, compression = 0, filter = 0;
  png_get_IHDR(png, info, &h->width, &h->height, &h->bit_depth, &h->color_type, &interlace,
               &compression, &filter);
  return true;
}

bool pngSetTransforms(png_structp png, png_infop info, const PngHeader* h, PngTarget target,
                      std::size_t* rowbytes) {
  if (setjmp(png_jmpbuf(png))) return false;
  if (h->bit_depth < 8 && (h->color_type == PNG_COLOR_TYPE_GRAY))
    png_set_expand_gray_1_2_4_to_8(png);
  if (target == PngTarget::Rgb8) {
    if (h->color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (h->bit_depth == 16) png_set_scale_16(png);
    if (h->color_type == PNG_COLOR_TYPE_GRAY || h->color_type == PNG_COLOR_TYPE_GRAY_ALPHA)
      png_set_gray_to_rgb(png);
    if (h->color_type & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
  } else if (target == PngTarget::Gray16 && h->bit_depth == 16) {
    png_set_swap(png);  // PNG stores 16-bit samples big-endian
  }
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  *rowbytes = png_get_rowbytes(png, info);
  return true;
}

bool pngReadRows(png_structp png, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  return true;
}

struct PngReadGuard {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~PngReadGuard() {
    if (png) png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
  }
};

// The common PNGs (8-bit gray, 16-bit gray, 8-bit RGB; not interlaced) decoded directly:
// libdeflate inflates the image data in one call, about three times zlib's speed. Anything
// else, and any file this path finds a fault in, goes to libpng, which gives the error.

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

// Paeth predictor without branches: the neighbour (a left, b up, c up-left) nearest a + b − c.
inline unsigned paeth(unsigned a, unsigned b, unsigned c) {
  const int pa = std::abs(static_cast<int>(b) - static_cast<int>(c));
  const int pb = std::abs(static_cast<int>(a) - static_cast<int>(c));
  const int pc = std::abs(static_cast<int>(a) + static_cast<int>(b) - 2 * static_cast<int>(c));
  const unsigned bc = pb <= pc ? b : c;
  return (pa <= pb && pa <= pc) ? a : bc;
}

// Reverses the PNG filter of one row (`prev` = the previous output row, zeros for the first).
template <std::size_t Bpp>
bool unfilterRow(unsigned filter, const unsigned char* in, const unsigned char* prev,
                 unsigned char* cur, std::size_t rowbytes) {
  switch (filter) {
    case 0:
      std::memcpy(cur, in, rowbytes);
      return true;
    case 1:
      for (std::size_t x = 0; x < Bpp; ++x) cur[x] = in[x];
      for (std::size_t x = Bpp; x < rowbytes; ++x)
        cur[x] = static_cast<unsigned char>(in[x] + cur[x - Bpp]);
      return true;
    case 2:
      for (std::size_t x = 0; x < rowbytes; ++x) cur[x] = static_cast<unsigned char>(in[x] + prev[x]);
      return true;
    case 3:
      for (std::size_t x = 0; x < Bpp; ++x) cur[x] = static_cast<unsigned char>(in[x] + (prev[x] >> 1));
      for (std::size_t x = Bpp; x < rowbytes; ++x)
        cur[x] = static_cast<unsigned char>(in[x] + ((unsigned{cur[x - Bpp]} + prev[x]) >> 1));
      return true;
    case 4:
      for (std::size_t x = 0; x < Bpp; ++x) cur[x] = static_cast<unsigned char>(in[x] + prev[x]);
      for (std::size_t x = Bpp; x < rowbytes; ++x)
        cur[x] = static_cast<unsigned char>(in[x] + paeth(cur[x - Bpp], prev[x], prev[x - Bpp]));
      return true;
    default:
      return false;
  }
}

// Reverses the PNG filters of `rows` (each 1 filter byte + rowbytes) into `out`.
template <std::size_t Bpp>
bool unfilterRows(const unsigned char* rows, std::size_t height, std::size_t rowbytes,
                  unsigned char* out) {
  const std::vector<unsigned char> zeros(rowbytes, 0);
  for (std::size_t y = 0; y < height; ++y) {
    const unsigned char* in = rows + y * (rowbytes + 1);
    unsigned char* cur = out + y * rowbytes;
    if (!unfilterRow<Bpp>(in[0], in + 1, y ? cur - rowbytes : zeros.data(), cur, rowbytes))
      return false;
  }
  return true;
}

/// The fast path, decoded straight into the image (T: the target's pixel type); nullopt where
/// libpng must decide.
template <class T>
std::optional<Image<T>> decodePngDirect(const std::vector<unsigned char>& bytes, PngTarget target) {
  const unsigned char* p = bytes.data();
  const std::size_t n = bytes.size();
  if (!isPng(bytes)) return std::nullopt;
  std::size_t pos = 8;
  std::uint32_t w = 0, h = 0;
  int depth = 0, type = -1;
  std::vector<unsigned char> idat;
  const unsigned char* single = nullptr;  // the image data when it is one chunk
  std::size_t single_size = 0, idat_chunks = 0;
  bool header = false, end = false;
  while (!end) {
    if (n - pos < 12) return std::nullopt;
    const std::uint32_t len = be32(p + pos);
    if (len > n - pos - 12) return std::nullopt;
    const unsigned char* type_and_data = p + pos + 4;
    if (libdeflate_crc32(0, type_and_data, len + 4) != be32(type_and_data + 4 + len))
      return std::nullopt;
    const unsigned char* data = type_and_data + 4;
    const bool critical = !(type_and_data[0] & 0x20);
    if (std::memcmp(type_and_data, "IHDR", 4) == 0) {
      if (header || len != 13) return std::nullopt;
      w = be32(data);
      h = be32(data + 4);
      depth = data[8];
      type = data[9];
      if (data[10] != 0 || data[11] != 0 || data[12] != 0) return std::nullopt;  // interlaced, …
      header = true;
    } else if (std::memcmp(type_and_data, "IDAT", 4) == 0) {
      if (!header) return std::nullopt;
      if (idat_chunks == 0) {
        single = data;
        single_size = len;
      } else {
        if (idat_chunks == 1) idat.assign(single, single + single_size);
        idat.insert(idat.end(), data, data + len);
      }
      ++idat_chunks;
    } else if (std::memcmp(type_and_data, "IEND", 4) == 0) {
      end = true;
    } else if (critical || !header) {
      return std::nullopt;  // PLTE and unknown critical chunks: libpng's business
    }
    pos += 12 + len;
  }
  if (!header || idat_chunks == 0 || w == 0 || h == 0) return std::nullopt;
  if (static_cast<std::size_t>(w) * h > kMaxPixels) return std::nullopt;
  std::size_t bpp = 0;
  if (target == PngTarget::Gray16 && type == 0 && depth == 16) bpp = 2;
  else if (target == PngTarget::Gray8 && type == 0 && depth == 8) bpp = 1;
  else if (target == PngTarget::Rgb8 && type == 2 && depth == 8) bpp = 3;
  else return std::nullopt;
  const std::size_t rowbytes = static_cast<std::size_t>(w) * bpp;
  const std::size_t raw_size = (rowbytes + 1) * h;
  if (raw_size / kMaxDeflateRatio > n) return std::nullopt;  // libpng's path names the problem
  thread_local std::vector<unsigned char> raw;
  raw.resize(raw_size);
  libdeflate_decompressor* decompressor = detail::threadDecompressor();
  if (!decompressor) return std::nullopt;
  const unsigned char* z = idat_chunks == 1 ? single : idat.data();
  const std::size_t z_size = idat_chunks == 1 ? single_size : idat.size();
  std::size_t produced = 0;
  if (libdeflate_zlib_decompress(decompressor, z, z_size, raw.data(), raw_size, &produced) !=
          LIBDEFLATE_SUCCESS ||
      produced != raw_size)
    return std::nullopt;
  if (bpp != sizeof(T)) return std::nullopt;
  std::vector<T> pixels(static_cast<std::size_t>(w) * h);
  auto* out = reinterpret_cast<unsigned char*>(pixels.data());
  const bool unfiltered = bpp == 1   ? unfilterRows<1>(raw.data(), h, rowbytes, out)
                          : bpp == 2 ? unfilterRows<2>(raw.data(), h, rowbytes, out)
                                     : unfilterRows<3>(raw.data(), h, rowbytes, out);
  if (!unfiltered) return std::nullopt;
  if constexpr (std::is_same_v<T, std::uint16_t>)  // big-endian samples to host order
    for (std::uint16_t& v : pixels) v = static_cast<std::uint16_t>((v >> 8) | (v << 8));
  return Image<T>(static_cast<int>(w), static_cast<int>(h), std::move(pixels));
}

/// Decodes into rows of `pixel_bytes` bytes per pixel; returns width/height.
std::vector<unsigned char> decodePng(const std::vector<unsigned char>& bytes, const fs::path& file,
                                     PngTarget target, int& width, int& height,
                                     int& bytes_per_pixel) {
  PngContext ctx;
  ctx.data = bytes.data();
  ctx.size = bytes.size();
  PngReadGuard g;
  g.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &ctx, pngError, pngWarning);
  if (!g.png) throw std::runtime_error("png_create_read_struct failed");
  g.info = png_create_info_struct(g.png);
  if (!g.info) throw std::runtime_error("png_create_info_struct failed");
  // libpng allocates some chunks' declared length (eXIf) before reading them: every chunk up to
  // IEND must fit in the file, and decompressed text and profiles are limited to the file's size
  // or 8 MB.
  for (std::size_t pos = 8; isPng(bytes) && pos + 8 <= bytes.size();) {
    const std::uint32_t len = be32(bytes.data() + pos);
    if (len > bytes.size() - pos - 8 || bytes.size() - pos - 8 - len < 4)
      throw InputError(file, "truncated PNG: a chunk declares " + std::to_string(len) +
                                 " bytes at offset " + std::to_string(pos) + " of " +
                                 std::to_string(bytes.size()));
    if (std::memcmp(bytes.data() + pos + 4, "IEND", 4) == 0) break;
    pos += 12 + std::size_t{len};
  }
  png_set_chunk_malloc_max(g.png, std::max<std::size_t>(bytes.size(), std::size_t{8} << 20));
  const auto fail = [&](const char* stage) {
    return InputError(file, std::string("corrupt PNG (") + stage + "): " + ctx.message);
  };
  PngHeader h;
  if (!pngReadHeader(g.png, g.info, &h)) throw fail("header");
  if (static_cast<std::size_t>(h.width) * h.height > kMaxPixels || h.width > 1u << 30 ||
      h.height > 1u << 30)
    throw InputError(file, "PNG image too large (" + std::to_string(h.width) + "x" +
                               std::to_string(h.height) + ")");
  {
    const int channels = h.color_type == PNG_COLOR_TYPE_RGB          ? 3
                         : h.color_type == PNG_COLOR_TYPE_RGB_ALPHA  ? 4
                         : h.color_type == PNG_COLOR_TYPE_GRAY_ALPHA ? 2
                                                                     : 1;
    const std::size_t data_bytes =
        (static_cast<std::size_t>(h.width) * channels * h.bit_depth + 7) / 8 * h.height;
    if (data_bytes / kMaxDeflateRatio > bytes.size())
      throw InputError(file, "corrupt PNG: a " + std::to_string(h.width) + "x" +
                                 std::to_string(h.height) + " image cannot fit in " +
                                 std::to_string(bytes.size()) + " bytes");
  }
  if (target != PngTarget::Rgb8) {
    if (h.color_type != PNG_COLOR_TYPE_GRAY)
      throw InputError(
          file, "not a single-channel gray PNG (colour type " + std::to_string(h.color_type) + ")");
    if (target == PngTarget::Gray8 && h.bit_depth == 16)
      throw InputError(file, "16-bit PNG where an 8-bit one is expected");
  }
  std::size_t rowbytes = 0;
  if (!pngSetTransforms(g.png, g.info, &h, target, &rowbytes)) throw fail("header");
  bytes_per_pixel =
      target == PngTarget::Rgb8 ? 3 : (target == PngTarget::Gray16 && h.bit_depth == 16 ? 2 : 1);
  if (rowbytes != static_cast<std::size_t>(h.width) * static_cast<std::size_t>(bytes_per_pixel))
    throw InputError(file, "unsupported PNG layout");
  std::vector<unsigned char> pixels(rowbytes * h.height);
  std::vector<png_bytep> rows(h.height);
  for (png_uint_32 y = 0; y < h.height; ++y)
    rows[y] = pixels.data() + static_cast<std::size_t>(y) * rowbytes;
  if (!pngReadRows(g.png, rows.data())) throw fail("image data");
  width = static_cast<int>(h.width);
  height = static_cast<int>(h.height);
  return pixels;
}

// ---------------------------------------------------------------------------------------------
// PNG encoding

struct PngSink {
  std::vector<unsigned char>* out = nullptr;
  char message[256] = {};
};

void pngWriteError(png_structp png, png_const_charp msg) {
  auto* sink = static_cast<PngSink*>(png_get_error_ptr(png));
  std::snprintf(sink->message, sizeof sink->message, "%s", msg ? msg : "libpng error");
  png_longjmp(png, 1);
}

void pngWrite(png_structp png, png_bytep data, std::size_t n) {
  auto* sink = static_cast<PngSink*>(png_get_io_ptr(png));
  try {
    sink->out->insert(sink->out->end(), data, data + n);
  } catch (...) {
    png_error(png, "out of memory");
  }
}
void pngFlush(png_structp) {}

bool pngEncode(png_structp png, png_infop info, png_uint_32 w, png_uint_32 h, int depth,
               int color_type, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_write_fn(png, png_get_error_ptr(png), pngWrite, pngFlush);
  png_set_IHDR(png, info, w, h, depth, color_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, info);
  return true;
}

void encodePng(const fs::path& file, int width, int height, int depth, int color_type,
               const unsigned char* pixels, std::size_t rowbytes) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("writePng: empty image");
  std::vector<unsigned char> out;
  PngSink sink;
  sink.out = &out;
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &sink, pngWriteError, pngWarning);
  if (!png) throw std::runtime_error("png_create_write_struct failed");
  png_infop info = png_create_info_struct(png);
  std::vector<png_bytep> rows(static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y)
    rows[static_cast<std::size_t>(y)] =
        const_cast<png_bytep>(pixels + static_cast<std::size_t>(y) * rowbytes);
  const bool ok =
      info && pngEncode(png, info, static_cast<png_uint_32>(width),
                        static_cast<png_uint_32>(height), depth, color_type, rows.data());
  png_destroy_write_struct(&png, info ? &info : nullptr);
  if (!ok) throw InputError(file, std::string("cannot encode PNG: ") + sink.message);
  writeBytes(file, out.data(), out.size());
}

// ---------------------------------------------------------------------------------------------
// JPEG

struct JpegError {
  jpeg_error_mgr pub;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

void jpegErrorExit(j_common_ptr cinfo) {
  auto* err = reinterpret_cast<JpegError*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, err->message);
  std::longjmp(err->jump, 1);
}

// Warnings that mean the image data is incomplete or corrupt are errors here.
void jpegEmitMessage(j_common_ptr cinfo, int level) {
  if (level >= 0) return;
  const int code = cinfo->err->msg_code;
  if (code == JWRN_JPEG_EOF || code == JWRN_HIT_MARKER || code == JWRN_MUST_RESYNC ||
      code == JWRN_HUFF_BAD_CODE || code == JWRN_NOT_SEQUENTIAL)
    jpegErrorExit(cinfo);
  cinfo->err->num_warnings++;
}

void initJpegError(JpegError& err) {
  jpeg_std_error(&err.pub);
  err.pub.error_exit = jpegErrorExit;
  err.pub.emit_message = jpegEmitMessage;
  err.message[0] = '\0';
}

bool jpegStart(jpeg_decompress_struct* cinfo, JpegError* err, bool* created,
               const unsigned char* data, std::size_t size) {
  if (setjmp(err->jump)) return false;
  jpeg_create_decompress(cinfo);
  *created = true;
  jpeg_mem_src(cinfo, data, static_cast<unsigned long>(size));
  jpeg_read_header(cinfo, TRUE);
  cinfo->out_color_space = JCS_RGB;
  jpeg_calc_output_dimensions(cinfo);
  return true;
}

bool jpegDecode(jpeg_decompress_struct* cinfo, JpegError* err, unsigned char* pixels,
                std::size_t stride) {
  if (setjmp(err->jump)) return false;
  jpeg_start_decompress(cinfo);
  while (cinfo->output_scanline < cinfo->output_height) {
    JSAMPROW row = pixels + static_cast<std::size_t>(cinfo->output_scanline) * stride;
    jpeg_read_scanlines(cinfo, &row, 1);
  }
  jpeg_finish_decompress(cinfo);
  return true;
}

ColorImage decodeJpeg(const std::vector<unsigned char>& bytes, const fs::path& file) {
  jpeg_decompress_struct cinfo;
  JpegError err;
  initJpegError(err);
  cinfo.err = &err.pub;
  bool created = false;
  struct Guard {
    jpeg_decompress_struct* c;
    bool* created;
    ~Guard() {
      if (*created) jpeg_destroy_decompress(c);
    }
  } guard{&cinfo, &created};
  if (!jpegStart(&cinfo, &err, &created, bytes.data(), bytes.size()))
    throw InputError(file, std::string("corrupt JPEG: ") + err.message);
  const std::size_t w = cinfo.output_width, h = cinfo.output_height;
  if (w == 0 || h == 0 || w * h > kMaxPixels)
    throw InputError(
        file, "JPEG image size " + std::to_string(w) + "x" + std::to_string(h) + " not supported");
  if (w * h > kSmallJpegPixels && w * h / kMaxJpegPixelsPerByte > bytes.size())
    throw InputError(file, "corrupt JPEG: a " + std::to_string(w) + "x" + std::to_string(h) +
                               " image cannot fit in " + std::to_string(bytes.size()) + " bytes");
  if (cinfo.output_components != 3) throw InputError(file, "unsupported JPEG colour space");
  ColorImage img(static_cast<int>(w), static_cast<int>(h));
  if (!jpegDecode(&cinfo, &err, reinterpret_cast<unsigned char*>(img.data()), w * 3))
    throw InputError(file, std::string("corrupt JPEG: ") + err.message);
  return img;
}

/// A libjpeg destination that appends to a byte vector.
struct JpegSink {
  jpeg_destination_mgr pub;
  std::vector<unsigned char>* out;
  unsigned char buffer[1 << 16];
};

void jpegSinkInit(j_compress_ptr cinfo) {
  auto* sink = reinterpret_cast<JpegSink*>(cinfo->dest);
  sink->pub.next_output_byte = sink->buffer;
  sink->pub.free_in_buffer = sizeof sink->buffer;
}

void jpegSinkAppend(j_compress_ptr cinfo, std::size_t n) {
  auto* sink = reinterpret_cast<JpegSink*>(cinfo->dest);
  try {
    sink->out->insert(sink->out->end(), sink->buffer, sink->buffer + n);
  } catch (...) {
    ERREXIT(cinfo, JERR_OUT_OF_MEMORY);
  }
}

boolean jpegSinkEmpty(j_compress_ptr cinfo) {
  auto* sink = reinterpret_cast<JpegSink*>(cinfo->dest);
  jpegSinkAppend(cinfo, sizeof sink->buffer);
  jpegSinkInit(cinfo);
  return TRUE;
}

void jpegSinkTerm(j_compress_ptr cinfo) {
  auto* sink = reinterpret_cast<JpegSink*>(cinfo->dest);
  jpegSinkAppend(cinfo, sizeof sink->buffer - sink->pub.free_in_buffer);
}

bool jpegEncode(jpeg_compress_struct* cinfo, JpegError* err, bool* created, JpegSink* sink,
                const unsigned char* pixels, int width, int height, int quality) {
  if (setjmp(err->jump)) return false;
  jpeg_create_compress(cinfo);
  *created = true;
  sink->pub.init_destination = jpegSinkInit;
  sink->pub.empty_output_buffer = jpegSinkEmpty;
  sink->pub.term_destination = jpegSinkTerm;
  cinfo->dest = &sink->pub;
  cinfo->image_width = static_cast<JDIMENSION>(width);
  cinfo->image_height = static_cast<JDIMENSION>(height);
  cinfo->input_components = 3;
  cinfo->in_color_space = JCS_RGB;
  jpeg_set_defaults(cinfo);
  jpeg_set_quality(cinfo, quality, TRUE);
  jpeg_start_compress(cinfo, TRUE);
  while (cinfo->next_scanline < cinfo->image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(pixels + static_cast<std::size_t>(cinfo->next_scanline) *
                                                     3 * static_cast<std::size_t>(width));
    jpeg_write_scanlines(cinfo, &row, 1);
  }
  jpeg_finish_compress(cinfo);
  return true;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

ColorImage readColorImage(const fs::path& file) {
  const std::vector<unsigned char> bytes = readFileBytes<unsigned char>(file);
  if (isJpeg(bytes)) return decodeJpeg(bytes, file);
  if (!isPng(bytes)) throw InputError(file, "not a PNG or JPEG file");
  if (auto direct = decodePngDirect<Rgb8>(bytes, PngTarget::Rgb8)) return std::move(*direct);
  int w = 0, h = 0, bpp = 0;
  std::vector<unsigned char> pixels = decodePng(bytes, file, PngTarget::Rgb8, w, h, bpp);
  ColorImage img(w, h);
  std::memcpy(img.data(), pixels.data(), pixels.size());
  return img;
}

Image<std::uint16_t> readPng16(const fs::path& file) {
  const std::vector<unsigned char> bytes = readFileBytes<unsigned char>(file);
  if (!isPng(bytes)) throw InputError(file, "not a PNG file");
  if (auto direct = decodePngDirect<std::uint16_t>(bytes, PngTarget::Gray16))
    return std::move(*direct);
  int w = 0, h = 0, bpp = 0;
  const std::vector<unsigned char> pixels = decodePng(bytes, file, PngTarget::Gray16, w, h, bpp);
  Image<std::uint16_t> img(w, h);
  if (bpp == 2) {
    std::memcpy(img.data(), pixels.data(), pixels.size());
  } else {
    for (std::size_t i = 0; i < img.size(); ++i) img.data()[i] = pixels[i];
  }
  return img;
}

GrayImage readPng8(const fs::path& file) {
  const std::vector<unsigned char> bytes = readFileBytes<unsigned char>(file);
  if (!isPng(bytes)) throw InputError(file, "not a PNG file");
  if (auto direct = decodePngDirect<std::uint8_t>(bytes, PngTarget::Gray8)) return std::move(*direct);
  int w = 0, h = 0, bpp = 0;
  const std::vector<unsigned char> pixels = decodePng(bytes, file, PngTarget::Gray8, w, h, bpp);
  GrayImage img(w, h);
  std::memcpy(img.data(), pixels.data(), pixels.size());
  return img;
}

void writePng(const fs::path& file, const ColorImage& image) {
  encodePng(file, image.width(), image.height(), 8, PNG_COLOR_TYPE_RGB,
            reinterpret_cast<const unsigned char*>(image.data()),
            static_cast<std::size_t>(image.width()) * 3);
}

void writePng(const fs::path& file, const GrayImage& image) {
  encodePng(file, image.width(), image.height(), 8, PNG_COLOR_TYPE_GRAY, image.data(),
            static_cast<std::size_t>(image.width()));
}

void writePng(const fs::path& file, const Image<std::uint16_t>& image) {
  std::vector<unsigned char> be(image.size() * 2);
  for (std::size_t i = 0; i < image.size(); ++i) {
    be[2 * i] = static_cast<unsigned char>(image.data()[i] >> 8);
    be[2 * i + 1] = static_cast<unsigned char>(image.data()[i] & 0xff);
  }
  encodePng(file, image.width(), image.height(), 16, PNG_COLOR_TYPE_GRAY, be.data(),
            static_cast<std::size_t>(image.width()) * 2);
}

void writeJpeg(const fs::path& file, const ColorImage& image, int quality) {
  if (image.width() <= 0 || image.height() <= 0)
    throw std::invalid_argument("writeJpeg: empty image");
  if (quality < 1 || quality > 100)
    throw std::invalid_argument("writeJpeg: quality must be in 1..100");
  if (image.width() > JPEG_MAX_DIMENSION || image.height() > JPEG_MAX_DIMENSION)
    throw std::invalid_argument("writeJpeg: image too large for JPEG");
  jpeg_compress_struct cinfo;
  JpegError err;
  initJpegError(err);
  cinfo.err = &err.pub;
  bool created = false;
  std::vector<unsigned char> out;
  auto sink = std::make_unique<JpegSink>();
  sink->out = &out;
  const bool ok = jpegEncode(&cinfo, &err, &created, sink.get(),
                             reinterpret_cast<const unsigned char*>(image.data()), image.width(),
                             image.height(), quality);
  if (created) jpeg_destroy_compress(&cinfo);
  if (!ok) throw InputError(file, std::string("cannot encode JPEG: ") + err.message);
  writeBytes(file, out.data(), out.size());
}

}  // namespace og
