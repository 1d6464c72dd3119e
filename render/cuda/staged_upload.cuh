#pragma once
// Host → device copies through pinned memory: the brick pool's uploads (DeviceBuffer::upload),
// which the renderer issues from several threads at once (Renderer::integrate). A synchronous
// cudaMemcpy from pageable memory stages the bytes through the driver's buffer and waits for
// each copy: one thread, 3.2 GB/s for a first frame's 1.8 GB of split bricks on the H100. Here
// each thread copies into one of two halves of its own pinned buffer and sends them with
// cudaMemcpyAsync on its own stream, so the caller's memory is free again on return and the
// DMA of one half overlaps the filling of the other. The streams are blocking streams, so
// whatever is next issued on the legacy default stream — the frame's kernel, an image download
// — waits for every copy issued before it. A copy larger than a half goes synchronously.

#include <cstddef>

namespace svx::render::cuda {

// Throws DeviceError naming `what` when a copy (or the thread's staging buffer) fails.
void staged_upload(void* device_dst, const void* host_src, std::size_t bytes, const char* what);

}  // namespace svx::render::cuda
