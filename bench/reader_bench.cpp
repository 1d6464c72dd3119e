// svx_reader_bench: the cost of reading a box through the TIFF-stack and Zarr readers against
// reading the same voxels from a raw file, all in the page cache (docs/INPUTS.md reports it).
//
//   svx_reader_bench DIR [--dims X,Y,Z] [--repeat R] [--readers tiff_raw,zarr_raw,...]
//
// Writes DIR/v.raw (u16, with sidecar), DIR/tiff_raw/ (one uncompressed single-strip TIFF per
// slice), DIR/tiff_deflate/ (Deflate, 16-row strips), DIR/zarr_raw/ and DIR/zarr_blosc/ (64³
// chunks, uncompressed / Blosc lz4 + shuffle), reads each once to warm the page cache, then
// times R reads of each box and prints the best time and its ratio to raw.
//
// For the compressed layouts it also times the codec alone: the compressed strips (chunks) the
// box needs, loaded into memory beforehand, decompressed side by side on the same TBB threads
// the readers use — libdeflate, libtiff's own Deflate codec, for the TIFF strips,
// blosc_decompress_ctx for the chunks — with no file opened, no header parsed and nothing
// copied into the box. No reader of these files can be faster than that; the "x codec" column
// is what the reader costs beyond it.

#include <blosc.h>
#include <fmt/format.h>
#include <libdeflate.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tiffio.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <vector>

#include "io/volume_reader.h"

namespace fs = std::filesystem;

namespace {

uint16_t value_at(int64_t x, int64_t y, int64_t z) {
  // Smooth with some structure, so compressors neither win nor lose absurdly.
  return uint16_t((x * 3 + y * 5) / 4 + z * 11 + ((x ^ y ^ z) & 7));
}

void write_tiffs(const std::string& dir, svx::Index3 d, uint16_t compression, uint32_t rps) {
  fs::create_directories(dir);
  std::vector<uint16_t> row(std::size_t(d.x));
  for (int64_t z = 0; z < d.z; ++z) {
    TIFF* tif = TIFFOpen(fmt::format("{}/slice_{:04d}.tif", dir, z).c_str(), "w");
    TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, uint32_t(d.x));
    TIFFSetField(tif, TIFFTAG_IMAGELENGTH, uint32_t(d.y));
    TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, 16);
    TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1);
    TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
    TIFFSetField(tif, TIFFTAG_COMPRESSION, compression);
    TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, rps ? rps : uint32_t(d.y));
    for (int64_t y = 0; y < d.y; ++y) {
      for (int64_t x = 0; x < d.x; ++x) row[std::size_t(x)] = value_at(x, y, z);
      TIFFWriteScanline(tif, row.data(), uint32_t(y), 0);
    }
    TIFFClose(tif);
  }
}

void write_zarr(const std::string& dir, svx::Index3 d, bool blosc, int64_t c) {
  fs::create_directories(dir);
  std::ofstream(dir + "/.zarray") << fmt::format(
      R"({{"zarr_format": 2, "shape": [{}, {}, {}], "chunks": [{}, {}, {}], "dtype": "<u2",
          "compressor": {}, "fill_value": 0, "order": "C", "filters": null}})",
      d.z, d.y, d.x, c, c, c,
      blosc ? R"({"id": "blosc", "cname": "lz4", "clevel": 5, "shuffle": 1})" : "null");
  std::vector<uint16_t> chunk(std::size_t(c * c * c));
  std::vector<char> out(chunk.size() * 2 + BLOSC_MAX_OVERHEAD);
  for (int64_t gz = 0; gz * c < d.z; ++gz)
    for (int64_t gy = 0; gy * c < d.y; ++gy)
      for (int64_t gx = 0; gx * c < d.x; ++gx) {
        for (int64_t z = 0; z < c; ++z)
          for (int64_t y = 0; y < c; ++y)
            for (int64_t x = 0; x < c; ++x)
              chunk[std::size_t((z * c + y) * c + x)] =
                  value_at(gx * c + x, gy * c + y, gz * c + z);
        std::ofstream f(fmt::format("{}/{}.{}.{}", dir, gz, gy, gx), std::ios::binary);
        if (blosc) {
          const int n = blosc_compress_ctx(5, BLOSC_SHUFFLE, 2, chunk.size() * 2, chunk.data(),
                                           out.data(), out.size(), "lz4", 0, 1);
          f.write(out.data(), n);
        } else {
          f.write(reinterpret_cast<const char*>(chunk.data()), std::streamsize(chunk.size() * 2));
        }
      }
}

void write_raw(const std::string& path, svx::Index3 d) {
  std::ofstream f(path, std::ios::binary);
  std::vector<uint16_t> plane(std::size_t(d.x * d.y));
  for (int64_t z = 0; z < d.z; ++z) {
    for (int64_t y = 0; y < d.y; ++y)
      for (int64_t x = 0; x < d.x; ++x) plane[std::size_t(y * d.x + x)] = value_at(x, y, z);
    f.write(reinterpret_cast<const char*>(plane.data()), std::streamsize(plane.size() * 2));
  }
  std::ofstream(path + ".toml") << fmt::format("dims = [{}, {}, {}]\ntype = \"u16\"\n", d.x, d.y,
                                               d.z);
}

double best_seconds(const svx::VolumeReader& r, const svx::Box3& box, int repeat,
                    std::vector<std::byte>& buf) {
  buf.resize(std::size_t(box.volume()) * 2);
  r.read_box(box, buf);  // warm the page cache
  double best = 1e30;
  for (int i = 0; i < repeat; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    r.read_box(box, buf);
    best = std::min(best,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

// The compressed units a box needs, each in memory, and the bytes each decompresses to.
struct CompressedUnits {
  std::vector<std::vector<char>> units;
  std::size_t unit_bytes = 0;
};

std::vector<char> read_file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// The Deflate strips of the box's rows in each of its slices (16-row strips, as written).
CompressedUnits tiff_strips(const std::string& dir, const svx::Box3& box) {
  CompressedUnits c;
  for (int64_t z = box.lo.z; z < box.hi.z; ++z) {
    TIFF* tif = TIFFOpen(fmt::format("{}/slice_{:04d}.tif", dir, z).c_str(), "r");
    uint32_t rps = 0;
    TIFFGetField(tif, TIFFTAG_ROWSPERSTRIP, &rps);
    c.unit_bytes = std::size_t(TIFFStripSize(tif));
    for (uint32_t s = uint32_t(box.lo.y) / rps; s * rps < uint32_t(box.hi.y); ++s) {
      std::vector<char> raw(std::size_t(TIFFRawStripSize(tif, s)));
      TIFFReadRawStrip(tif, s, raw.data(), tmsize_t(raw.size()));
      c.units.push_back(std::move(raw));
    }
    TIFFClose(tif);
  }
  return c;
}

// The Blosc chunks (64³, files z.y.x) the box touches.
CompressedUnits zarr_chunks(const std::string& dir, const svx::Box3& box, int64_t edge) {
  CompressedUnits c;
  c.unit_bytes = std::size_t(edge * edge * edge) * 2;
  for (int64_t z = box.lo.z / edge; z * edge < box.hi.z; ++z)
    for (int64_t y = box.lo.y / edge; y * edge < box.hi.y; ++y)
      for (int64_t x = box.lo.x / edge; x * edge < box.hi.x; ++x)
        c.units.push_back(read_file_bytes(fmt::format("{}/{}.{}.{}", dir, z, y, x)));
  return c;
}

// Best of `repeat` parallel decompressions of every unit; exits if one fails.
double codec_seconds(const CompressedUnits& c, bool deflate, int repeat) {
  struct Scratch {
    libdeflate_decompressor* d = libdeflate_alloc_decompressor();
    std::vector<char> out;
    ~Scratch() { libdeflate_free_decompressor(d); }
  };
  tbb::enumerable_thread_specific<Scratch> scratch;
  auto once = [&] {
    tbb::parallel_for(std::size_t(0), c.units.size(), [&](std::size_t i) {
      Scratch& s = scratch.local();
      s.out.resize(c.unit_bytes);
      const std::vector<char>& in = c.units[i];
      std::size_t got = 0;
      const bool ok = deflate ? libdeflate_zlib_decompress(s.d, in.data(), in.size(), s.out.data(),
                                                           s.out.size(), &got) == LIBDEFLATE_SUCCESS
                              : blosc_decompress_ctx(in.data(), s.out.data(), s.out.size(), 1) ==
                                    int(c.unit_bytes);
      if (!ok) {
        std::fprintf(stderr, "codec: unit %zu did not decompress\n", i);
        std::exit(1);
      }
    });
  };
  once();
  double best = 1e30;
  for (int i = 0; i < repeat; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    once();
    best = std::min(best,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"box reads through the TIFF and Zarr readers vs raw"};
  std::string dir;
  std::vector<int64_t> dims{512, 512, 256};
  int repeat = 5;
  std::vector<std::string> readers{"tiff_raw", "tiff_deflate", "zarr_raw", "zarr_blosc"};
  app.add_option("dir", dir)->required();
  app.add_option("--readers", readers, "which layouts to time beside raw")
      ->delimiter(',')
      ->check(CLI::IsMember({"tiff_raw", "tiff_deflate", "zarr_raw", "zarr_blosc"}));
  app.add_option("--dims", dims)->delimiter(',')->expected(3);
  app.add_option("--repeat", repeat);
  CLI11_PARSE(app, argc, argv);
  const svx::Index3 d{dims[0], dims[1], dims[2]};
  fs::create_directories(dir);
  if (!fs::exists(dir + "/v.raw")) {
    write_raw(dir + "/v.raw", d);
    write_tiffs(dir + "/tiff_raw", d, COMPRESSION_NONE, 0);
    write_tiffs(dir + "/tiff_deflate", d, COMPRESSION_ADOBE_DEFLATE, 16);
    write_zarr(dir + "/zarr_raw", d, false, 64);
    write_zarr(dir + "/zarr_blosc", d, true, 64);
  }
  const std::vector<std::pair<const char*, svx::Box3>> boxes{
      {"slab (full x, y; 32 z)", {{0, 0, d.z / 2}, {d.x, d.y, d.z / 2 + 32}}},
      {"interior 200^3",
       {{d.x / 2 - 100, d.y / 2 - 100, d.z / 2 - 100},
        {d.x / 2 + 100, d.y / 2 + 100, d.z / 2 + 100}}},
      {"chunk-aligned 128^3", {{128, 128, 64}, {256, 256, 192}}},
  };
  const auto raw = svx::open_volume(dir + "/v.raw");
  std::vector<std::byte> buf, ref;
  std::printf("volume %lldx%lldx%lld u16, best of %d reads after one warm-up read\n",
              (long long)d.x, (long long)d.y, (long long)d.z, repeat);
  std::printf("%-24s %-14s %10s %8s %10s %8s\n", "box", "reader", "ms", "x raw", "codec ms",
              "x codec");
  for (const auto& [name, box] : boxes) {
    const double t_raw = best_seconds(*raw, box, repeat, ref);
    std::printf("%-24s %-14s %10.2f %8.2f\n", name, "raw", t_raw * 1e3, 1.0);
    for (const std::string& layout : readers) {
      const char* sub = layout.c_str();
      const std::string path = dir + "/" + layout;
      const auto r = svx::open_volume(path);
      const double t = best_seconds(*r, box, repeat, buf);
      if (buf != ref) {
        std::fprintf(stderr, "%s: voxels differ from raw\n", sub);
        return 1;
      }
      double t_codec = 0.0;
      if (layout == "tiff_deflate") {
        t_codec = codec_seconds(tiff_strips(path, box), true, repeat);
      } else if (layout == "zarr_blosc") {
        t_codec = codec_seconds(zarr_chunks(path, box, 64), false, repeat);
      }
      if (t_codec > 0.0) {
        std::printf("%-24s %-14s %10.2f %8.2f %10.2f %8.2f\n", name, sub, t * 1e3, t / t_raw,
                    t_codec * 1e3, t / t_codec);
      } else {
        std::printf("%-24s %-14s %10.2f %8.2f\n", name, sub, t * 1e3, t / t_raw);
      }
    }
  }
  return 0;
}
