// The gzip/zlib random-access index: the first 4 bytes choose read offsets, the rest is the
// compressed stream. A small checkpoint spacing and cap make the index checkpoint, thin out and
// resume from checkpoints even on small inputs; verify() then decodes the whole stream.
#include "fuzz_support.h"
#include "io/inflate_index.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size < 4) return 0;
  const std::string path = svx::fuzz::write_scratch("v.gz", data + 4, size - 4);
  svx::fuzz::expect_clean([&] {
    svx::InflateIndexOptions options;
    options.min_spacing = 1 + data[0] * 64u;
    options.max_checkpoints = 2 + (data[1] & 7u);
    const svx::InflateIndex index(path, 0, svx::InflateIndex::kToEndOfFile, options);
    std::vector<std::byte> dst(1 + data[2] * 16u);
    const uint64_t far = uint64_t(data[3]) << 10;
    for (const uint64_t at : {far, uint64_t{0}, far / 2, far + 1}) {
      try {
        index.read(at, dst);
      } catch (const svx::InputError&) {  // past the end, or corrupt: the next read restarts
      }
    }
    index.verify();
    const uint64_t total = index.scan_to_end();
    if (total > 0) index.read(total - 1, std::span(dst.data(), 1));
  });
  return 0;
}
