#include "og/io/npz.hpp"

#include <libdeflate.h>
#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <ostream>
#include <stdexcept>

#include "og/core/error.hpp"
#include "og/io/file_bytes.hpp"
#include "og/io/atomic_output.hpp"
#include "inflate.hpp"

namespace fs = std::filesystem;

namespace og {

namespace {

constexpr std::uint32_t kLocalSig = 0x04034b50, kCentralSig = 0x02014b50, kEndSig = 0x06054b50;
constexpr std::uint32_t kZip64EndSig = 0x06064b50, kZip64LocatorSig = 0x07064b50;
constexpr std::uint16_t kZip64ExtraId = 0x0001;
constexpr std::uint16_t kDosTime = 0;                           // 00:00:00
constexpr std::uint16_t kDosDate = (0u << 9) | (1u << 5) | 1u;  // 1980-01-01
constexpr std::uint64_t k32 = 0xffffffffu;

std::uint16_t get16(const std::byte* p) {
  return static_cast<std::uint16_t>(static_cast<unsigned>(p[0]) |
                                    (static_cast<unsigned>(p[1]) << 8));
}
std::uint32_t get32(const std::byte* p) {
  return static_cast<std::uint32_t>(get16(p)) | (static_cast<std::uint32_t>(get16(p + 2)) << 16);
}
std::uint64_t get64(const std::byte* p) {
  return static_cast<std::uint64_t>(get32(p)) | (static_cast<std::uint64_t>(get32(p + 4)) << 32);
}

std::uint32_t crc32Of(const std::byte* data, std::size_t size) {
  return libdeflate_crc32(0, data, size);
}

/// Raw-deflate decompression of exactly `out_size` bytes (libdeflate: whole-buffer, about
/// three times zlib's speed); false on corrupt, short or long data.
bool inflateRaw(const std::byte* in, std::size_t in_size, std::byte* out, std::size_t out_size,
                std::string& error) {
  libdeflate_decompressor* decompressor = detail::threadDecompressor();
  if (!decompressor) {
    error = "cannot allocate a decompressor";
    return false;
  }
  std::size_t produced = 0;
  switch (libdeflate_deflate_decompress(decompressor, in, in_size, out, out_size, &produced)) {
    case LIBDEFLATE_SUCCESS:
      break;
    case LIBDEFLATE_INSUFFICIENT_SPACE:
      error = "decompressed data is larger than recorded";
      return false;
    default:
      error = "corrupt or truncated compressed data";
      return false;
  }
  if (produced != out_size) {
    error = "decompressed size " + std::to_string(produced) + " differs from recorded " +
            std::to_string(out_size);
    return false;
  }
  return true;
}

std::vector<std::byte> deflateRaw(const std::vector<std::byte>& in) {
  z_stream zs{};
  if (deflateInit2(&zs, Z_DEFAULT_COMPRESSION, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw std::runtime_error("zlib deflateInit2 failed");
  std::vector<std::byte> out(std::max<std::size_t>(64, in.size() / 4 + 64));
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(in.data()));
  std::size_t in_left = in.size(), produced = 0;
  while (true) {
    if (zs.avail_in == 0 && in_left > 0) {
      zs.avail_in = static_cast<uInt>(std::min<std::size_t>(in_left, 1u << 30));
      in_left -= zs.avail_in;
    }
    if (produced == out.size()) out.resize(out.size() * 2);
    zs.next_out = reinterpret_cast<Bytef*>(out.data() + produced);
    zs.avail_out = static_cast<uInt>(std::min<std::size_t>(out.size() - produced, 1u << 30));
    const uInt before = zs.avail_out;
    const int rc = deflate(&zs, in_left == 0 ? Z_FINISH : Z_NO_FLUSH);
    produced += before - zs.avail_out;
    if (rc == Z_STREAM_END) break;
    if (rc != Z_OK && rc != Z_BUF_ERROR) {
      deflateEnd(&zs);
      throw std::runtime_error("zlib deflate failed");
    }
  }
  deflateEnd(&zs);
  out.resize(produced);
  return out;
}

struct Writer {
  std::ostream& out;
  std::uint64_t pos = 0;
  void bytes(const void* p, std::size_t n) {
    out.write(static_cast<const char*>(p), static_cast<std::streamsize>(n));
    pos += n;
  }
  void u16(std::uint64_t v) {
    const unsigned char b[2] = {static_cast<unsigned char>(v), static_cast<unsigned char>(v >> 8)};
    bytes(b, 2);
  }
  void u32(std::uint64_t v) {
    u16(v & 0xffff);
    u16((v >> 16) & 0xffff);
  }
  void u64(std::uint64_t v) {
    u32(v & k32);
    u32(v >> 32);
  }
};

struct CentralEntry {
  std::string name;
  std::uint16_t method = 0, flags = 0;
  std::uint32_t crc = 0;
  std::uint64_t csize = 0, usize = 0, offset = 0;
};

struct Reader {
  const std::vector<std::byte>& bytes;
  const fs::path& file;
  [[noreturn]] void fail(const std::string& what) const { throw InputError(file, what); }
  const std::byte* at(std::uint64_t offset, std::uint64_t n, const char* what) const {
    if (offset > bytes.size() || n > bytes.size() - offset)
      fail(std::string("truncated zip archive (") + what + ")");
    return bytes.data() + offset;
  }
};

/// Overrides the 0xffffffff fields of an entry from its zip64 extra field.
void applyZip64(const Reader& r, const std::byte* extra, std::size_t len, CentralEntry& e,
                bool need_offset) {
  std::size_t p = 0;
  while (p + 4 <= len) {
    const std::uint16_t id = get16(extra + p), size = get16(extra + p + 2);
    if (p + 4 + size > len) r.fail("corrupt zip extra field");
    if (id == kZip64ExtraId) {
      std::size_t q = p + 4;
      const auto take = [&](std::uint64_t& field) {
        if (q + 8 > p + 4 + size) r.fail("corrupt zip64 extra field");
        field = get64(extra + q);
        q += 8;
      };
      if (e.usize == k32) take(e.usize);
      if (e.csize == k32) take(e.csize);
      if (need_offset && e.offset == k32) take(e.offset);
      return;
    }
    p += 4 + size;
  }
}

NpzArchive parseArchive(const std::vector<std::byte>& bytes, const fs::path& file) {
  const Reader r{bytes, file};
  if (bytes.size() < 22)
    r.fail(bytes.empty() ? "empty file, not a zip archive" : "not a zip archive (too short)");
  if (get32(bytes.data()) != kLocalSig && get32(bytes.data()) != kEndSig)
    r.fail("not a zip archive (bad magic)");
  // End of central directory: scan back over a possible comment.
  std::size_t eocd = std::string::npos;
  const std::size_t lowest = bytes.size() >= 22 + 0xffff ? bytes.size() - 22 - 0xffff : 0;
  for (std::size_t p = bytes.size() - 22 + 1; p-- > lowest;) {
    if (get32(bytes.data() + p) == kEndSig &&
        p + 22 + get16(bytes.data() + p + 20) == bytes.size()) {
      eocd = p;
      break;
    }
  }
  if (eocd == std::string::npos) r.fail("truncated zip archive (no end of central directory)");
  const std::byte* e = bytes.data() + eocd;
  std::uint64_t entries = get16(e + 10), cd_size = get32(e + 12), cd_offset = get32(e + 16);
  if (get16(e + 4) != 0 || get16(e + 6) != 0) r.fail("multi-disk zip archives are not supported");
  if (eocd >= 20 && get32(bytes.data() + eocd - 20) == kZip64LocatorSig) {
    const std::uint64_t z64 = get64(bytes.data() + eocd - 20 + 8);
    const std::byte* z = r.at(z64, 56, "zip64 end of central directory");
    if (get32(z) != kZip64EndSig) r.fail("corrupt zip64 end of central directory");
    entries = get64(z + 32);
    cd_size = get64(z + 40);
    cd_offset = get64(z + 48);
  }
  r.at(cd_offset, cd_size, "central directory");

  NpzArchive archive;
  std::uint64_t p = cd_offset;
  for (std::uint64_t i = 0; i < entries; ++i) {
    const std::byte* c = r.at(p, 46, "central directory");
    if (get32(c) != kCentralSig) r.fail("corrupt zip central directory");
    const std::uint16_t flags = get16(c + 8);
    CentralEntry entry;
    entry.method = get16(c + 10);
    entry.crc = get32(c + 16);
    entry.csize = get32(c + 20);
    entry.usize = get32(c + 24);
    const std::uint16_t name_len = get16(c + 28), extra_len = get16(c + 30),
                        comment_len = get16(c + 32);
    entry.offset = get32(c + 42);
    const std::byte* tail =
        r.at(p + 46, std::uint64_t{name_len} + extra_len + comment_len, "central directory");
    entry.name.assign(reinterpret_cast<const char*>(tail), name_len);
    applyZip64(r, tail + name_len, extra_len, entry, true);
    p += 46 + std::uint64_t{name_len} + extra_len + comment_len;

    const std::string where = "member '" + entry.name + "'";
    if (flags & 0x1) r.fail(where + " is encrypted");
    if (entry.method != 0 && entry.method != 8)
      r.fail(where + " uses unsupported compression method " + std::to_string(entry.method));
    const std::byte* local = r.at(entry.offset, 30, "local header");
    if (get32(local) != kLocalSig) r.fail(where + ": corrupt local header");
    const std::uint64_t data_start = entry.offset + 30 + get16(local + 26) + get16(local + 28);
    const std::byte* data = r.at(data_start, entry.csize, "member data");
    if (entry.method == 0 && entry.csize != entry.usize) r.fail(where + ": stored sizes disagree");
    // Deflate expands at most ~1032:1; a larger claim is a corrupt header, not a real member.
    if (entry.method == 8 && entry.usize / 1032 > entry.csize + 1)
      r.fail(where + ": implausible uncompressed size " + std::to_string(entry.usize));

    std::vector<std::byte> content;
    if (entry.method == 0) {
      content.assign(data, data + entry.csize);
    } else {
      content.resize(entry.usize);
      std::string error;
      if (!inflateRaw(data, entry.csize, content.data(), content.size(), error))
        r.fail(where + ": " + error);
    }
    if (crc32Of(content.data(), content.size()) != entry.crc)
      r.fail(where + ": CRC mismatch (corrupt data)");

    std::string key = entry.name;
    if (key.size() > 4 && key.compare(key.size() - 4, 4, ".npy") == 0) key.resize(key.size() - 4);
    if (key.empty() || key.back() == '/') continue;  // folder entries
    try {
      archive[key] = parseNpy(std::move(content), key);
    } catch (const InputError& err) {
      // parseNpy names the member; re-attribute to the archive.
      std::string msg = err.what();
      if (msg.rfind(key + ": ", 0) == 0) msg = msg.substr(key.size() + 2);
      r.fail(where + ": " + msg);
    }
  }
  return archive;
}

}  // namespace

NpzArchive readNpz(const fs::path& file) {
  std::vector<std::byte> bytes = readFileBytes<std::byte>(file);
  return parseArchive(bytes, file);
}

void writeNpz(const fs::path& file, const NpzArchive& archive, bool compress) {
  writeFileAtomic(file, [&](std::ostream& os) {
    Writer w{os};
    std::vector<CentralEntry> central;
    for (const auto& [key, array] : archive) {
      CentralEntry e;
      e.name = key + ".npy";
      if (e.name.size() > 0xffff) throw std::invalid_argument("writeNpz: member name too long");
      const std::vector<std::byte> raw = serializeNpy(array);
      e.crc = crc32Of(raw.data(), raw.size());
      e.usize = raw.size();
      e.offset = w.pos;
      std::vector<std::byte> packed;
      if (compress) {
        packed = deflateRaw(raw);
        e.method = 8;
      }
      const std::vector<std::byte>& body = compress ? packed : raw;
      e.csize = body.size();
      const bool z64 = e.usize >= k32 || e.csize >= k32;
      e.flags = std::any_of(e.name.begin(), e.name.end(), [](char ch) { return (ch & 0x80) != 0; })
                    ? 0x800  // UTF-8 name
                    : 0;
      w.u32(kLocalSig);
      w.u16(z64 ? 45 : 20);  // version needed
      w.u16(e.flags);
      w.u16(e.method);
      w.u16(kDosTime);
      w.u16(kDosDate);
      w.u32(e.crc);
      w.u32(z64 ? k32 : e.csize);
      w.u32(z64 ? k32 : e.usize);
      w.u16(e.name.size());
      w.u16(z64 ? 20 : 0);
      w.bytes(e.name.data(), e.name.size());
      if (z64) {
        w.u16(kZip64ExtraId);
        w.u16(16);
        w.u64(e.usize);
        w.u64(e.csize);
      }
      w.bytes(body.data(), body.size());
      central.push_back(std::move(e));
    }
    const std::uint64_t cd_offset = w.pos;
    for (const CentralEntry& e : central) {
      const bool big_u = e.usize >= k32, big_c = e.csize >= k32, big_o = e.offset >= k32;
      const std::uint16_t extra = static_cast<std::uint16_t>((big_u + big_c + big_o) * 8);
      const bool z64 = extra > 0;
      w.u32(kCentralSig);
      w.u16(z64 ? 45 : 20);  // version made by (MS-DOS attributes)
      w.u16(z64 ? 45 : 20);  // version needed
      w.u16(e.flags);
      w.u16(e.method);
      w.u16(kDosTime);
      w.u16(kDosDate);
      w.u32(e.crc);
      w.u32(big_c ? k32 : e.csize);
      w.u32(big_u ? k32 : e.usize);
      w.u16(e.name.size());
      w.u16(z64 ? extra + 4 : 0);
      w.u16(0);  // comment
      w.u16(0);  // disk
      w.u16(0);  // internal attributes
      w.u32(0);  // external attributes
      w.u32(big_o ? k32 : e.offset);
      w.bytes(e.name.data(), e.name.size());
      if (z64) {
        w.u16(kZip64ExtraId);
        w.u16(extra);
        if (big_u) w.u64(e.usize);
        if (big_c) w.u64(e.csize);
        if (big_o) w.u64(e.offset);
      }
    }
    const std::uint64_t cd_size = w.pos - cd_offset;
    const std::uint64_t n = central.size();
    if (n >= 0xffff || cd_size >= k32 || cd_offset >= k32) {
      const std::uint64_t z64_end = w.pos;
      w.u32(kZip64EndSig);
      w.u64(44);
      w.u16(45);
      w.u16(45);
      w.u32(0);
      w.u32(0);
      w.u64(n);
      w.u64(n);
      w.u64(cd_size);
      w.u64(cd_offset);
      w.u32(kZip64LocatorSig);
      w.u32(0);
      w.u64(z64_end);
      w.u32(1);
    }
    w.u32(kEndSig);
    w.u16(0);
    w.u16(0);
    w.u16(std::min<std::uint64_t>(n, 0xffff));
    w.u16(std::min<std::uint64_t>(n, 0xffff));
    w.u32(std::min<std::uint64_t>(cd_size, k32));
    w.u32(std::min<std::uint64_t>(cd_offset, k32));
    w.u16(0);
  });
}

}  // namespace og
