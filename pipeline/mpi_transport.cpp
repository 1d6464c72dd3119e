#include "pipeline/mpi_transport.h"

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "core/error.h"

namespace svx {
namespace {

constexpr int kProgressTag = 12;
constexpr int kSubscribeTag = 13;  // "tell me when you commit": no payload
constexpr int kNoticeTag = 14;     // "I committed": the sender's commit count

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) {
    char text[MPI_MAX_ERROR_STRING];
    int length = 0;
    MPI_Error_string(rc, text, &length);
    throw MpiError(std::string(what) + ": " + std::string(text, std::size_t(length)));
  }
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

MpiSession::~MpiSession() {
  MPI_Finalize();
}

std::string MpiTransport::broadcast(const std::string& from_root) {
  uint64_t size = from_root.size();
  check(MPI_Bcast(&size, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD), "broadcast");
  std::string text = rank() == 0 ? from_root : std::string(size, '\0');
  if (size > 0) check(MPI_Bcast(text.data(), int(size), MPI_CHAR, 0, MPI_COMM_WORLD), "broadcast");
  return text;
}

std::vector<double> MpiTransport::gather(double value) {
  std::vector<double> all(rank() == 0 ? std::size_t(size()) : 0);
  check(MPI_Gather(&value, 1, MPI_DOUBLE, all.data(), 1, MPI_DOUBLE, 0, MPI_COMM_WORLD), "gather");
  return all;
}

std::vector<std::string> MpiTransport::gather_on_root_node(const std::string& value) {
  // The ranks of one shared-memory node, ordered by world rank: world rank 0 is rank 0 of its
  // node's communicator, and every node gathers on its first rank (only the root keeps it).
  MPI_Comm node = MPI_COMM_NULL;
  check(MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank(), MPI_INFO_NULL, &node),
        "node communicator");
  int node_rank = 0, node_size = 1;
  MPI_Comm_rank(node, &node_rank);
  MPI_Comm_size(node, &node_size);
  const int length = int(value.size());
  std::vector<int> lengths(node_rank == 0 ? std::size_t(node_size) : 0);
  std::vector<int> offsets(lengths.size());
  int rc = MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, node);
  std::string all;
  if (rc == MPI_SUCCESS) {
    int total = 0;
    for (std::size_t i = 0; i < lengths.size(); ++i) {
      offsets[i] = total;
      total += lengths[i];
    }
    all.resize(std::size_t(total));
    rc = MPI_Gatherv(value.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(),
                     MPI_CHAR, 0, node);
  }
  MPI_Comm_free(&node);
  check(rc, "gather on the node");
  std::vector<std::string> values;
  if (rank() != 0) return values;
  for (std::size_t i = 0; i < lengths.size(); ++i)
    values.push_back(all.substr(std::size_t(offsets[i]), std::size_t(lengths[i])));
  return values;
}

void MpiTransport::barrier(const std::function<void()>& poll) {
  MPI_Request request;
  check(MPI_Ibarrier(MPI_COMM_WORLD, &request), "barrier");
  int done = 0;
  while (true) {
    check(MPI_Test(&request, &done, MPI_STATUS_IGNORE), "barrier");
    if (poll) poll();
    if (done) return;
    serve();  // ranks still waiting for units may subscribe with this one
    take_notices(true);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

void MpiSession::abort(int code) const {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::abort();
}

struct MpiTransport::Pending {
  uint64_t work[2] = {0, 0};  // done, of which resumed
  MPI_Request request = MPI_REQUEST_NULL;
};

MpiTransport::~MpiTransport() {
  for (Pending* p : pending_) {
    MPI_Wait(&p->request, MPI_STATUS_IGNORE);
    delete p;
  }
  // Left only when the build failed before settle_commits: the messages are a few bytes, sent
  // eagerly; their requests are released without waiting for a receiver that may be gone.
  for (Pending* p : sent_) {
    MPI_Request_free(&p->request);
    delete p;
  }
}

void MpiTransport::send(int rank, int tag, uint64_t value) {
  std::erase_if(sent_, [](Pending* p) {
    int done = 0;
    MPI_Test(&p->request, &done, MPI_STATUS_IGNORE);
    if (done) delete p;
    return done != 0;
  });
  auto* p = new Pending{{value, 0}, MPI_REQUEST_NULL};
  check(MPI_Isend(p->work, tag == kNoticeTag ? 1 : 0, MPI_UINT64_T, rank, tag, MPI_COMM_WORLD,
                  &p->request),
        "commit notice");
  sent_.push_back(p);
  ++messages_sent_;
}

void MpiTransport::notify(int rank) {
  told_[std::size_t(rank)] = commits_;
  send(rank, kNoticeTag, commits_);
}

int MpiTransport::take_subscription() {
  int flag = 0;
  MPI_Status status;
  check(MPI_Iprobe(MPI_ANY_SOURCE, kSubscribeTag, MPI_COMM_WORLD, &flag, &status), "subscribe");
  if (!flag) return -1;
  check(MPI_Recv(nullptr, 0, MPI_UINT64_T, status.MPI_SOURCE, kSubscribeTag, MPI_COMM_WORLD,
                 MPI_STATUS_IGNORE),
        "subscribe");
  ++messages_received_;
  return status.MPI_SOURCE;
}

void MpiTransport::progress() {
  int flag = 0;
  check(MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE),
        "progress");
}

void MpiTransport::serve() {
  progress();
  for (int w = take_subscription(); w >= 0; w = take_subscription()) {
    if (commits_ > told_[std::size_t(w)]) {
      notify(w);
    } else if (std::find(owed_.begin(), owed_.end(), w) == owed_.end()) {
      owed_.push_back(w);
    }
  }
}

std::vector<int> MpiTransport::take_notices(bool discard) {
  progress();
  std::vector<int> from;
  while (true) {
    int flag = 0;
    MPI_Status status;
    check(MPI_Iprobe(MPI_ANY_SOURCE, kNoticeTag, MPI_COMM_WORLD, &flag, &status), "commit notice");
    if (!flag) return from;
    uint64_t count = 0;
    check(MPI_Recv(&count, 1, MPI_UINT64_T, status.MPI_SOURCE, kNoticeTag, MPI_COMM_WORLD,
                   MPI_STATUS_IGNORE),
          "commit notice");
    ++messages_received_;
    if (!discard && std::find(from.begin(), from.end(), status.MPI_SOURCE) == from.end())
      from.push_back(status.MPI_SOURCE);
  }
}

void MpiTransport::announce_commit() {
  ++commits_;
  serve();
  for (int w : owed_) notify(w);
  owed_.clear();
}

std::vector<int> MpiTransport::wait_for_commits(bool first, std::chrono::milliseconds timeout) {
  if (first) {
    for (int r = 0; r < size(); ++r)
      if (r != rank()) send(r, kSubscribeTag, 0);
  }
  const auto end = std::chrono::steady_clock::now() + timeout;
  for (auto pause = std::chrono::microseconds(100);;
       pause = std::min(2 * pause, decltype(pause)(2000))) {
    serve();
    std::vector<int> from = take_notices(false);
    if (!from.empty()) {
      for (int r : from) send(r, kSubscribeTag, 0);  // still waiting, presumably: next notice
      return from;
    }
    if (std::chrono::steady_clock::now() >= end) return from;
    std::this_thread::sleep_for(pause);
  }
}

void MpiTransport::settle_commits() {
  // No rank waits any more, so no subscription is sent from here on; what is in flight is
  // received and dropped until every message sent has been received somewhere.
  while (true) {
    while (take_subscription() >= 0) {
    }
    take_notices(true);
    int64_t in_flight = messages_sent_ - messages_received_, total = 0;
    check(MPI_Allreduce(&in_flight, &total, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD),
          "commit notices");
    if (total == 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  for (Pending* p : sent_) {
    MPI_Wait(&p->request, MPI_STATUS_IGNORE);
    delete p;
  }
  sent_.clear();
  owed_.clear();
}

void MpiTransport::report_progress(uint64_t work, uint64_t resumed) {
  // Finished sends release their buffers first.
  std::erase_if(pending_, [](Pending* p) {
    int done = 0;
    MPI_Test(&p->request, &done, MPI_STATUS_IGNORE);
    if (done) delete p;
    return done != 0;
  });
  auto* p = new Pending{{work, resumed}, MPI_REQUEST_NULL};
  check(MPI_Isend(p->work, 2, MPI_UINT64_T, 0, kProgressTag, MPI_COMM_WORLD, &p->request),
        "progress");
  pending_.push_back(p);
}

std::pair<uint64_t, uint64_t> MpiTransport::drain_progress() {
  progress();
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
