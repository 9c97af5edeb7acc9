// Writing RGB images as PNG files without zlib: the image data goes into a
// zlib stream made of stored (uncompressed) deflate blocks, with CRC-32 and
// Adler-32 computed here. Files are larger than compressed PNGs (3 bytes
// per pixel plus a byte per row) but every PNG reader accepts them, and
// the bytes depend only on the pixels.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace vtm {

// An 8-bit RGB image, rows top to bottom, 3 bytes per pixel.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // 3 * width * height

  RgbImage() = default;
  // A width x height image filled with (r, g, b).
  RgbImage(int w, int h, uint8_t r = 255, uint8_t g = 255, uint8_t b = 255);
  uint8_t* at(int x, int y) { return &rgb[3 * (size_t(y) * size_t(width) + size_t(x))]; }
  const uint8_t* at(int x, int y) const {
    return &rgb[3 * (size_t(y) * size_t(width) + size_t(x))];
  }
};

// CRC-32 (ISO 3309 / PNG: polynomial 0xEDB88320 reflected, initial and
// final xor 0xFFFFFFFF) of n bytes, continuing from `crc` (0 to start).
uint32_t crc32(const uint8_t* data, size_t n, uint32_t crc = 0);
// Adler-32 (RFC 1950) of n bytes, continuing from `adler` (1 to start).
uint32_t adler32(const uint8_t* data, size_t n, uint32_t adler = 1);

// The bytes of a PNG file (signature, IHDR: 8-bit RGB, no interlace; one
// IDAT; IEND) holding the image, each row with filter type 0.
// Errors: Error(Usage) for an empty image or one whose pixel array does not
// match its size, or more than 2^30 bytes of image data.
std::string encode_png(const RgbImage& image);

// Writes encode_png(image) to path atomically; throws Error(CannotCreate).
void write_png(const std::string& path, const RgbImage& image);

}  // namespace vtm
