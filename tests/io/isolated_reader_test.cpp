// DICOM series and HDF5 datasets read in svx-read-worker (io/isolated_reader.h): the same
// volume, voxels and errors as in this process, and a worker that dies is an error naming the
// file, the library and the signal, never the end of the calling process.
#include "io/isolated_reader.h"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <thread>

#include "core/error.h"
#include "io/hdf5_reader.h"
#include "io_test_util.h"

namespace svx {
namespace {

using test::Bytes;

constexpr Index3 kDims{12, 7, 9};

// A u16 dataset "/v" of kDims, values from the voxel position.
Bytes write_u16_hdf5(const std::string& file) {
  Bytes data(static_cast<std::size_t>(kDims.product()) * 2);
  for (std::size_t i = 0; i < data.size() / 2; ++i) {
    const auto v = static_cast<uint16_t>(i * 37 % 65521);
    std::memcpy(data.data() + 2 * i, &v, 2);
  }
  std::lock_guard lock(hdf5_mutex());
  const hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const std::array<hsize_t, 3> extent{hsize_t(kDims.z), hsize_t(kDims.y), hsize_t(kDims.x)};
  const hid_t space = H5Screate_simple(3, extent.data(), nullptr);
  const hid_t ds = H5Dcreate2(f, "/v", H5T_STD_U16LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(H5Dwrite(ds, H5T_NATIVE_UINT16, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), 0);
  H5Dclose(ds);
  H5Sclose(space);
  H5Fclose(f);
  return data;
}

// Sets an environment variable for one scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (old_) {
      ::setenv(name_, old_->c_str(), 1);
    } else {
      ::unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

// This process's children (from /proc: the worker is the one svx-read-worker among them).
std::vector<pid_t> workers() {
  std::vector<pid_t> out;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream children(task.path() / "children");
    for (pid_t pid; children >> pid;) {
      std::ifstream comm("/proc/" + std::to_string(pid) + "/comm");
      std::string name;
      std::getline(comm, name);
      if (name.rfind("svx-read-worke", 0) == 0) out.push_back(pid);  // comm is 15 characters
    }
  }
  return out;
}

TEST(IsolatedReader, HdfDatasetsAreReadByTheWorkerAsInThisProcess) {
  test::TempDir dir;
  const std::string file = dir.file("v.h5");
  const Bytes volume = write_u16_hdf5(file);
  const auto before = workers().size();
  auto isolated = open_volume(file + ":/v");
  EXPECT_EQ(workers().size(), before + 1) << "no svx-read-worker child while the reader is open";
  const auto local = open_volume_in_process(file + ":/v");
  const VolumeInfo &a = isolated->info(), &b = local->info();
  EXPECT_EQ(a.path, b.path);
  EXPECT_EQ(a.format, b.format);
  EXPECT_EQ(a.dims, b.dims);
  EXPECT_EQ(a.type, b.type);
  EXPECT_EQ(a.byte_order, b.byte_order);
  EXPECT_EQ(a.spacing, b.spacing);
  EXPECT_EQ(a.data_files, b.data_files);
  EXPECT_EQ(a.details, b.details);
  EXPECT_EQ(a.warnings, b.warnings);
  test::expect_reads_match(*isolated, volume);
  // Reads from several threads at once are serialised onto the one worker.
  std::vector<std::thread> threads;
  std::atomic<int> wrong{0};
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      const Box3 box{{0, 0, t}, {kDims.x, kDims.y, t + 2}};
      for (int i = 0; i < 20; ++i) {
        if (test::read_box(*isolated, box) != test::extract_box(volume, kDims, 2, box)) ++wrong;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(wrong, 0);
  EXPECT_NO_THROW(isolated->verify());
  isolated.reset();
  EXPECT_EQ(workers().size(), before) << "a closed reader's worker is still there";
}

TEST(IsolatedReader, ErrorsComeBackWithTheirTypeAndMessage) {
  test::TempDir dir;
  const std::string file = dir.file("v.h5");
  write_u16_hdf5(file);
  std::string local;
  try {
    open_volume_in_process(file + ":/missing");
    FAIL() << "no error in process";
  } catch (const InputError& e) {
    local = e.what();
  }
  const auto before = workers().size();
  try {
    open_volume(file + ":/missing");
    FAIL() << "no error through the worker";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), local);
  }
  EXPECT_EQ(workers().size(), before) << "the failed open's worker is left behind (a zombie?)";
  // A box outside the volume: the worker's reader refuses it with the in-process message.
  const auto isolated = open_volume(file + ":/v");
  const auto in_process = open_volume_in_process(file + ":/v");
  const Box3 outside{{0, 0, 0}, {kDims.x + 1, 1, 1}};
  std::vector<std::byte> dst(static_cast<std::size_t>(outside.volume()) * 2);
  std::string expected;
  try {
    in_process->read_box(outside, dst);
  } catch (const Error& e) {
    expected = e.what();
  }
  ASSERT_FALSE(expected.empty());
  SVX_EXPECT_THROW_WITH(isolated->read_box(outside, dst), InputError, expected);
  EXPECT_EQ(test::read_box(*isolated, {{0, 0, 0}, {1, 1, 1}}),
            test::read_box(*in_process, {{0, 0, 0}, {1, 1, 1}}))
      << "the worker stays usable after an error";
}

TEST(IsolatedReader, AWorkerThatDiesIsAnErrorNamingFileLibraryAndSignal) {
  test::TempDir dir;
  const std::string file = dir.file("v.h5");
  write_u16_hdf5(file);
  const auto before = workers();
  const auto reader = open_volume(file + ":/v");
  std::vector<pid_t> now = workers();
  ASSERT_EQ(now.size(), before.size() + 1);
  // Killed as a library's crash would end it; the reader finds the socket closed and reaps it.
  ASSERT_EQ(::kill(now.back(), SIGKILL), 0);
  SVX_EXPECT_THROW_WITH(test::read_box(*reader, {{0, 0, 0}, {2, 2, 2}}), InputError, file,
                        "libhdf5 ended svx-read-worker with signal 9", "reading the box",
                        "the file is damaged");
  SVX_EXPECT_THROW_WITH(reader->verify(), InputError, "signal 9");  // and every later call
}

// The worker's reads of the file count (svx-build's input_read_bytes adds them to the rank's
// own): its /proc/self/io grows by at least the box's bytes; a dead worker's last counters stay;
// a reader of this process has none of its own.
TEST(IsolatedReader, WorkerIoCountsTheWorkersReads) {
  test::TempDir dir;
  const std::string file = dir.file("v.h5");
  write_u16_hdf5(file);
  const auto before = workers();
  const auto reader = open_volume(file + ":/v");
  const std::vector<pid_t> now = workers();
  ASSERT_EQ(now.size(), before.size() + 1);
  const ProcessIo opened = reader->worker_io();
  EXPECT_GT(opened.rchar, 0u) << "opening the file reads it";
  const Box3 box{{0, 0, 0}, kDims};
  test::read_box(*reader, box);
  const ProcessIo read = reader->worker_io();
  EXPECT_GE(read.rchar - opened.rchar, uint64_t(box.volume()) * 2);
  ASSERT_EQ(::kill(now.back(), SIGKILL), 0);
  EXPECT_THROW(test::read_box(*reader, box), InputError);
  EXPECT_EQ(reader->worker_io().rchar, read.rchar);

  const ScopedEnv env("SVX_READ_WORKER", "none");
  const auto local = open_volume(file + ":/v");
  test::read_box(*local, box);
  EXPECT_EQ(local->worker_io().rchar, 0u);
}

TEST(IsolatedReader, NoneReadsInThisProcessAndSaysSo) {
  test::TempDir dir;
  const std::string file = dir.file("v.h5");
  const Bytes volume = write_u16_hdf5(file);
  const ScopedEnv env("SVX_READ_WORKER", "none");
  const auto before = workers().size();
  const auto reader = open_volume(file + ":/v");
  EXPECT_EQ(workers().size(), before);
  ASSERT_FALSE(reader->info().warnings.empty());
  EXPECT_NE(reader->info().warnings.back().find("libhdf5 runs in this process"), std::string::npos);
  test::expect_reads_match(*reader, volume);
}

TEST(IsolatedReader, AMissingWorkerIsNamed) {
  test::TempDir dir;
  const std::string file = dir.file("v.h5");
  write_u16_hdf5(file);
  const ScopedEnv env("SVX_READ_WORKER", "/nonexistent/svx-read-worker");
  SVX_EXPECT_THROW_WITH(open_volume(file + ":/v"), UnavailableError, "SVX_READ_WORKER",
                        "/nonexistent/svx-read-worker");
}

}  // namespace
}  // namespace svx
