#include "render/image_io.h"

#include <fmt/format.h>
#include <png.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "render/display_pixel.h"

namespace svx::render {
namespace {

void put_le_float(std::vector<char>& out, float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, 4);
  for (int i = 0; i < 4; ++i) out.push_back(char((bits >> (8 * i)) & 0xFFu));
}

}  // namespace

void write_png(const std::filesystem::path& path, const std::vector<Rgba8>& pixels, int width,
               int height) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) throw IoError(describe_errno(path.string(), "cannot create PNG", errno));
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  if (png == nullptr || info == nullptr) {
    std::fclose(f);
    throw IoError(describe(path.string(), "libpng could not start"));
  }
  std::vector<uint8_t> row(std::size_t(width) * 3);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    throw IoError(describe(path.string(), "libpng failed to write the image"));
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const Rgba8 p = pixels[std::size_t(y) * std::size_t(width) + std::size_t(x)];
      row[3 * std::size_t(x) + 0] = p.r;
      row[3 * std::size_t(x) + 1] = p.g;
      row[3 * std::size_t(x) + 2] = p.b;
    }
    png_write_row(png, row.data());
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(f) != 0) throw IoError(describe_errno(path.string(), "cannot finish PNG", errno));
}

void write_png(const std::filesystem::path& path, const std::vector<Rgba>& image, int width,
               int height, std::array<float, 3> bg) {
  // The viewer's rule (render/display_pixel.h), so its screenshots equal these files.
  std::vector<Rgba8> pixels(image.size());
  for (std::size_t i = 0; i < image.size(); ++i)
    pixels[i] = display_pixel(image[i], Float3{bg[0], bg[1], bg[2]});
  write_png(path, pixels, width, height);
}

void write_float_image(const std::filesystem::path& path, const std::vector<Rgba>& image, int width,
                       int height) {
  std::vector<char> bytes;
  bytes.reserve(image.size() * 16);
  for (const Rgba& p : image) {
    put_le_float(bytes, p.r);
    put_le_float(bytes, p.g);
    put_le_float(bytes, p.b);
    put_le_float(bytes, p.a);
  }
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  if (!out) throw IoError(describe(path.string(), "cannot write float image"));
  const nlohmann::json header = {{"format", "svx-float-image"},
                                 {"version", 1},
                                 {"width", width},
                                 {"height", height},
                                 {"channels", 4},
                                 {"type", "float32"},
                                 {"byte_order", "little"},
                                 {"layout", "rgba-premultiplied"},
                                 {"origin", "top-left"}};
  std::ofstream json(path.string() + ".json");
  json << header.dump(2) << "\n";
  if (!json) throw IoError(describe(path.string() + ".json", "cannot write float image header"));
}

std::vector<Rgba> read_float_image(const std::filesystem::path& path, int& width, int& height) {
  std::ifstream json(path.string() + ".json");
  if (!json) throw InputError(describe(path.string() + ".json", "missing float image header"));
  nlohmann::json h;
  try {
    json >> h;
    width = h.at("width").get<int>();
    height = h.at("height").get<int>();
  } catch (const std::exception& e) {
    throw InputError(describe(path.string() + ".json", std::string("bad header: ") + e.what()));
  }
  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes(std::size_t(width) * std::size_t(height) * 16);
  in.read(bytes.data(), std::streamsize(bytes.size()));
  if (!in) throw InputError(describe(path.string(), "float image shorter than its header says"));
  std::vector<Rgba> image(std::size_t(width) * std::size_t(height));
  for (std::size_t i = 0; i < image.size(); ++i) {
    float v[4];
    for (int c = 0; c < 4; ++c) {
      uint32_t bits = 0;
      for (int b = 0; b < 4; ++b)
        bits |= uint32_t(uint8_t(bytes[16 * i + 4 * std::size_t(c) + std::size_t(b)])) << (8 * b);
      std::memcpy(&v[c], &bits, 4);
    }
    image[i] = {v[0], v[1], v[2], v[3]};
  }
  return image;
}

}  // namespace svx::render
