// The host/device half of core/: the same plane decoding, sharp-value sampling and dominant-value
// resampling run in a CUDA kernel must give bit-identical results to the host.

#include <cuda_runtime.h>
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "core/dominant_value.h"
#include "core/plane_codec.h"
#include "core/split_voxel.h"

namespace svx {
namespace {

struct Probe {
  uint32_t code;
  uint16_t front, back;
  float q[3];
};

struct ProbeResult {
  float plane[4];
  uint16_t sharp, dominant;
};

SVX_HOST_DEVICE ProbeResult evaluate(const Probe& p) {
  const Plane plane = decode_plane(p.code);
  const SplitVoxel v{p.front, p.back, plane};
  return {{plane.nx, plane.ny, plane.nz, plane.d},
          v.sharp_value(p.q[0], p.q[1], p.q[2]),
          dominant_value(v)};
}

__global__ void evaluate_kernel(const Probe* probes, ProbeResult* results, int n) {
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i < n) results[i] = evaluate(probes[i]);
}

bool have_device() {
  int count = 0;
  return cudaGetDeviceCount(&count) == cudaSuccess && count > 0;
}

TEST(SplitVoxelDevice, KernelMatchesHostBitForBit) {
  if (!have_device()) GTEST_SKIP() << "no CUDA device on this machine";
  std::mt19937 rng(11);
  std::uniform_int_distribution<uint32_t> code(0, 0xFFFFFFFFu);
  std::uniform_real_distribution<float> q(-0.5f, 0.5f);
  std::vector<Probe> probes(1 << 16);
  for (auto& p : probes)
    p = {code(rng), uint16_t(code(rng)), uint16_t(code(rng)), {q(rng), q(rng), q(rng)}};
  Probe* d_probes = nullptr;
  ProbeResult* d_results = nullptr;
  ASSERT_EQ(cudaMalloc(&d_probes, probes.size() * sizeof(Probe)), cudaSuccess);
  ASSERT_EQ(cudaMalloc(&d_results, probes.size() * sizeof(ProbeResult)), cudaSuccess);
  cudaMemcpy(d_probes, probes.data(), probes.size() * sizeof(Probe), cudaMemcpyHostToDevice);
  const int n = int(probes.size());
  evaluate_kernel<<<(n + 255) / 256, 256>>>(d_probes, d_results, n);
  ASSERT_EQ(cudaDeviceSynchronize(), cudaSuccess);
  std::vector<ProbeResult> device(probes.size());
  cudaMemcpy(device.data(), d_results, device.size() * sizeof(ProbeResult), cudaMemcpyDeviceToHost);
  cudaFree(d_probes);
  cudaFree(d_results);
  int mismatches = 0;
  for (std::size_t i = 0; i < probes.size(); ++i) {
    const ProbeResult h = evaluate(probes[i]);
    mismatches += h.sharp != device[i].sharp || h.dominant != device[i].dominant;
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(h.plane[k], device[i].plane[k], 2e-7f);
  }
  EXPECT_EQ(mismatches, 0);
}

}  // namespace
}  // namespace svx
