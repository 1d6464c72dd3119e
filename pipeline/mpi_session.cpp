#include "pipeline/mpi_session.h"

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "core/error.h"

namespace svx {
namespace {

constexpr int kHaloTag = 11;
constexpr int kProgressTag = 12;
constexpr std::size_t kChunk = std::size_t(1) << 30;  // MPI counts are int: move 1 GiB at a time

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) {
    char text[MPI_MAX_ERROR_STRING];
    int length = 0;
    MPI_Error_string(rc, text, &length);
    throw MpiError(std::string(what) + ": " + std::string(text, std::size_t(length)));
  }
}

// Sends `out` to `dest` and receives from `source` (either may be MPI_PROC_NULL), sizes first.
std::vector<uint8_t> sendrecv(const std::vector<uint8_t>& out, int dest, int source) {
  uint64_t out_size = out.size(), in_size = 0;
  check(MPI_Sendrecv(&out_size, 1, MPI_UINT64_T, dest, kHaloTag, &in_size, 1, MPI_UINT64_T, source,
                     kHaloTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
        "halo exchange (sizes)");
  if (source == MPI_PROC_NULL) in_size = 0;
  if (dest == MPI_PROC_NULL) out_size = 0;
  std::vector<uint8_t> in(in_size);
  for (std::size_t offset = 0; offset < std::max<uint64_t>(out_size, in_size); offset += kChunk) {
    const int send = int(std::min<uint64_t>(kChunk, out_size > offset ? out_size - offset : 0));
    const int recv = int(std::min<uint64_t>(kChunk, in_size > offset ? in_size - offset : 0));
    check(MPI_Sendrecv(send ? out.data() + offset : nullptr, send, MPI_BYTE, dest, kHaloTag,
                       recv ? in.data() + offset : nullptr, recv, MPI_BYTE, source, kHaloTag,
                       MPI_COMM_WORLD, MPI_STATUS_IGNORE),
          "halo exchange");
  }
  return in;
}

}  // namespace

MpiSession::MpiSession(int& argc, char**& argv) {
  int provided = 0;
  // TBB threads never call MPI: only the main thread does.
  if (MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
    throw MpiError("MPI_Init_thread failed");
  }
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() { MPI_Finalize(); }

std::string MpiSession::broadcast(const std::string& from_root) const {
  uint64_t size = from_root.size();
  check(MPI_Bcast(&size, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD), "broadcast");
  std::string text = rank_ == 0 ? from_root : std::string(size, '\0');
  if (size > 0) check(MPI_Bcast(text.data(), int(size), MPI_CHAR, 0, MPI_COMM_WORLD), "broadcast");
  return text;
}

std::vector<double> MpiSession::gather(double value) const {
  std::vector<double> all(rank_ == 0 ? std::size_t(size_) : 0);
  check(MPI_Gather(&value, 1, MPI_DOUBLE, all.data(), 1, MPI_DOUBLE, 0, MPI_COMM_WORLD), "gather");
  return all;
}

void MpiSession::barrier(const std::function<void()>& poll) const {
  MPI_Request request;
  check(MPI_Ibarrier(MPI_COMM_WORLD, &request), "barrier");
  int done = 0;
  while (true) {
    check(MPI_Test(&request, &done, MPI_STATUS_IGNORE), "barrier");
    if (poll) poll();
    if (done) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void MpiSession::abort(int code) const { MPI_Abort(MPI_COMM_WORLD, code); std::abort(); }

std::pair<std::vector<uint8_t>, std::vector<uint8_t>> MpiHaloExchange::exchange(
    const std::vector<uint8_t>& to_below, const std::vector<uint8_t>& to_above, bool has_below,
    bool has_above) {
  const int below = has_below ? session_.rank() - 1 : MPI_PROC_NULL;
  const int above = has_above ? session_.rank() + 1 : MPI_PROC_NULL;
  // Upward pass (send above, receive from below), then downward: no cycles, no deadlock.
  std::vector<uint8_t> from_below = sendrecv(to_above, above, below);
  std::vector<uint8_t> from_above = sendrecv(to_below, below, above);
  return {std::move(from_below), std::move(from_above)};
}

struct ProgressChannel::Pending {
  uint64_t work[2] = {0, 0};  // done, of which resumed
  MPI_Request request = MPI_REQUEST_NULL;
};

ProgressChannel::~ProgressChannel() {
  for (Pending* p : pending_) {
    MPI_Wait(&p->request, MPI_STATUS_IGNORE);
    delete p;
  }
}

void ProgressChannel::report(uint64_t work, uint64_t resumed) {
  // Finished sends release their buffers first.
  std::erase_if(pending_, [](Pending* p) {
    int done = 0;
    MPI_Test(&p->request, &done, MPI_STATUS_IGNORE);
    if (done) delete p;
    return done != 0;
  });
  auto* p = new Pending{{work, resumed}, MPI_REQUEST_NULL};
  check(MPI_Isend(p->work, 2, MPI_UINT64_T, 0, kProgressTag, MPI_COMM_WORLD, &p->request), "progress");
  pending_.push_back(p);
}

std::pair<uint64_t, uint64_t> ProgressChannel::drain() {
  std::pair<uint64_t, uint64_t> total{0, 0};
  while (true) {
    int flag = 0;
    MPI_Status status;
    check(MPI_Iprobe(MPI_ANY_SOURCE, kProgressTag, MPI_COMM_WORLD, &flag, &status), "progress");
    if (!flag) return total;
    uint64_t work[2] = {0, 0};
    check(MPI_Recv(work, 2, MPI_UINT64_T, status.MPI_SOURCE, kProgressTag, MPI_COMM_WORLD,
                   MPI_STATUS_IGNORE),
          "progress");
    total.first += work[0];
    total.second += work[1];
  }
}

}  // namespace svx
