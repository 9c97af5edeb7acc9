// Compiled as part of vtm.cpp. PNG output with stored deflate blocks.
#include "png.h"

#include <algorithm>
#include <cstdio>

#include "../../vtm.h"
#include "../../vtm/io/atomic_file.h"

namespace vtm {

RgbImage::RgbImage(int w, int h, uint8_t r, uint8_t g, uint8_t b) : width(w), height(h) {
  rgb.resize(3 * size_t(w > 0 ? w : 0) * size_t(h > 0 ? h : 0));
  for (size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = r;
    rgb[i + 1] = g;
    rgb[i + 2] = b;
  }
}

uint32_t crc32(const uint8_t* data, size_t n, uint32_t crc) {
  static const struct Table {
    uint32_t v[256];
    Table() {
      for (uint32_t i = 0; i < 256; ++i) {
        uint32_t c = i;
        for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        v[i] = c;
      }
    }
  } table;
  crc = ~crc;
  for (size_t i = 0; i < n; ++i) crc = table.v[(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

uint32_t adler32(const uint8_t* data, size_t n, uint32_t adler) {
  constexpr uint32_t kMod = 65521;
  uint32_t a = adler & 0xFFFF, b = adler >> 16;
  while (n > 0) {
    // 5552 bytes is the most that cannot overflow 32 bits before the modulo.
    const size_t chunk = n < 5552 ? n : 5552;
    for (size_t i = 0; i < chunk; ++i) {
      a += data[i];
      b += a;
    }
    a %= kMod;
    b %= kMod;
    data += chunk;
    n -= chunk;
  }
  return (b << 16) | a;
}

namespace png_detail {

void put32(std::string& out, uint32_t v) {
  out += char(v >> 24);
  out += char((v >> 16) & 0xFF);
  out += char((v >> 8) & 0xFF);
  out += char(v & 0xFF);
}

// Appends a chunk: length, type, data, CRC of type and data.
void chunk(std::string& out, const char type[4], const std::string& data) {
  put32(out, uint32_t(data.size()));
  const size_t start = out.size();
  out.append(type, 4);
  out += data;
  put32(out, crc32(reinterpret_cast<const uint8_t*>(out.data() + start), out.size() - start));
}

}  // namespace png_detail

std::string encode_png(const RgbImage& image) {
  using namespace png_detail;
  const int w = image.width, h = image.height;
  if (w <= 0 || h <= 0 || image.rgb.size() != 3 * size_t(w) * size_t(h))
    throw Error(Error::Code::Usage, "png: the image is empty or its pixels do not match its size");
  const size_t row = 3 * size_t(w);
  const size_t raw_size = (row + 1) * size_t(h);
  if (raw_size > (size_t(1) << 30)) throw Error(Error::Code::Usage, "png: the image is too large");
  // The filtered image data: a 0 (filter "none") before every row.
  std::string raw;
  raw.reserve(raw_size);
  for (int y = 0; y < h; ++y) {
    raw += '\0';
    raw.append(reinterpret_cast<const char*>(image.at(0, y)), row);
  }
  // zlib stream: CMF 0x78 (deflate, 32K window), FLG 0x01 (no dictionary,
  // fastest; 0x7801 is a multiple of 31), stored blocks of at most 65535
  // bytes (a header byte with BFINAL and BTYPE 00, then LEN and ~LEN little
  // endian), then the Adler-32 of the raw data, big endian.
  std::string z;
  z.reserve(raw.size() + raw.size() / 65535 * 5 + 16);
  z += char(0x78);
  z += char(0x01);
  size_t pos = 0;
  do {
    const size_t len = std::min<size_t>(65535, raw.size() - pos);
    const bool last = pos + len == raw.size();
    z += char(last ? 1 : 0);
    z += char(len & 0xFF);
    z += char(len >> 8);
    z += char(~len & 0xFF);
    z += char((~len >> 8) & 0xFF);
    z.append(raw, pos, len);
    pos += len;
  } while (pos < raw.size());
  put32(z, adler32(reinterpret_cast<const uint8_t*>(raw.data()), raw.size()));

  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  put32(ihdr, uint32_t(w));
  put32(ihdr, uint32_t(h));
  ihdr += char(8);  // bit depth
  ihdr += char(2);  // colour type: RGB
  ihdr += char(0);  // compression: deflate
  ihdr += char(0);  // filter method 0
  ihdr += char(0);  // no interlace
  chunk(png, "IHDR", ihdr);
  chunk(png, "IDAT", z);
  chunk(png, "IEND", std::string());
  return png;
}

void write_png(const std::string& path, const RgbImage& image) {
  const std::string bytes = encode_png(image);
  AtomicFile file(path);
  if (std::fwrite(bytes.data(), 1, bytes.size(), file.stream()) != bytes.size())
    throw Error(Error::Code::CannotCreate, "cannot write " + path);
  file.commit();
}

}  // namespace vtm
