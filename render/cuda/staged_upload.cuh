#pragma once
// Host → device copies through pinned memory: the brick pool's uploads (DeviceBuffer::upload),
// which the renderer issues from several threads at once (Renderer::integrate). A synchronous
// cudaMemcpy from pageable memory stages the bytes through the driver's buffer and waits for
// each copy: one thread, 3.2 GB/s for a first frame's 1.8 GB of split bricks on the H100. Here
// each copy borrows a stage — two halves of a pinned buffer and a stream of its own — copies
// into one half and sends it with cudaMemcpyAsync, so the caller's memory is free again on
// return and the DMA of one half overlaps the filling of the other. The stages are made up front
// (reserve_staged_uploads, when the backend allocates its pool): made on first use, one per
// uploading thread, the first progressive batch on an H100 paid 34 ms for 32 bricks, 16
// threads' cudaHostAlloc in a row, where later batches of 512 took 8 ms. The streams are blocking
// streams, so whatever is next issued on the legacy default stream — the frame's kernel, an image
// download — waits for every copy issued before it. A copy larger than a half goes synchronously.

#include <cstddef>

namespace svx::render::cuda {

// Makes stages for this many copies at once (more are made if ever needed).
void reserve_staged_uploads(std::size_t concurrent);
// Throws DeviceError naming `what` when a copy (or a staging buffer) fails.
void staged_upload(void* device_dst, const void* host_src, std::size_t bytes, const char* what);

}  // namespace svx::render::cuda
