// Issue 24's hostile cases of the hardware layer (docs/robustness.md "Hostile input, third pass"):
// the reachability map's cache file replaced by a FIFO, a huge sparse file, /dev/zero or a folder;
// the Kinova camera against a server that announces a long body and stalls, a stream slower than
// the frames asked for, a colour host that is wrong, a depth stream in the wrong format.

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "palpate/hardware/kinematics.h"
#include "palpate/hardware/kinova_camera.h"
#include "palpate/hardware/reachability_map.h"
#include "rtsp_server_util.h"
#include "temp_dir.h"

namespace palpate::hw {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

ReachabilityMapParams coarse() {
  ReachabilityMapParams p;
  p.cell = 0.05;
  p.direction_divisions = 4;
  p.samples = 300000;
  return p;
}

// The cache file's path (a first build writes it).
std::string cachePath(const std::string& dir) {
  const ReachabilityMapLoad first = loadOrBuildReachabilityMap(Gen3Kinematics{}, coarse(), dir);
  EXPECT_TRUE(first.built);
  return first.path;
}

// H1: `mkfifo D/gen3_reach_<hash>.bin` hung `study run` forever. The load runs on a thread; should
// it wait on the FIFO, the test opens the FIFO's other end after 30 s so that it ends, and fails.
TEST(HostileCache, AFifoInPlaceOfTheCacheIsRebuiltNotWaitedFor) {
  const palpate::testing::TempDir dir("palpate-cache-fifo");
  const std::string path = cachePath(dir.path());
  fs::remove(path);
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
  auto load = std::async(std::launch::async, [&] {
    return loadOrBuildReachabilityMap(Gen3Kinematics{}, coarse(), dir.path());
  });
  if (load.wait_for(std::chrono::seconds(30)) != std::future_status::ready) {
    const int w = ::open(path.c_str(), O_WRONLY | O_NONBLOCK);
    if (w >= 0) ::close(w);
    ADD_FAILURE() << "the load waited on the FIFO";
  }
  const ReachabilityMapLoad r = load.get();
  EXPECT_TRUE(r.built);
  EXPECT_THAT(r.note, HasSubstr(path + " is not a regular file"));
  EXPECT_TRUE(fs::is_regular_file(path)) << "the rebuilt map replaces the FIFO";
}

// T2: a 6 GB sparse cache file or a symlink to /dev/zero was read whole (40 s, 4 GB resident).
// Here the sparse file is 64 MB past the right size: it was read, then refused as corrupt.
TEST(HostileCache, ACacheOfAnotherSizeThanItsHeaderSaysIsNotRead) {
  const palpate::testing::TempDir dir("palpate-cache-size");
  const std::string path = cachePath(dir.path());
  const auto good = fs::file_size(path);
  ASSERT_EQ(::truncate(path.c_str(), static_cast<off_t>(good + (64u << 20))), 0);
  ReachabilityMapLoad r = loadOrBuildReachabilityMap(Gen3Kinematics{}, coarse(), dir.path());
  EXPECT_TRUE(r.built);
  EXPECT_THAT(r.note, HasSubstr("bytes where its header says " + std::to_string(good)));
  EXPECT_EQ(fs::file_size(path), good);

  fs::remove(path);
  fs::create_symlink("/dev/zero", path);
  r = loadOrBuildReachabilityMap(Gen3Kinematics{}, coarse(), dir.path());
  EXPECT_TRUE(r.built);
  EXPECT_THAT(r.note, HasSubstr(path + " is not a regular file"));
}

// U1: the cache path a directory: exit 3, "basic_filebuf::underflow error reading the file".
TEST(HostileCache, ACacheThatIsAFolderIsRebuiltInMemoryWithANote) {
  const palpate::testing::TempDir dir("palpate-cache-dir");
  const std::string path = cachePath(dir.path());
  fs::remove(path);
  fs::create_directory(path);
  ReachabilityMapLoad r;
  ASSERT_NO_THROW(r = loadOrBuildReachabilityMap(Gen3Kinematics{}, coarse(), dir.path()));
  EXPECT_TRUE(r.built);
  ASSERT_TRUE(r.map);
  EXPECT_THAT(r.note, HasSubstr(path + " is a directory: rebuilt it"));
  EXPECT_THAT(r.note, HasSubstr("it lives in this process only"));
}

// A TCP server on 127.0.0.1 (a free port) that answers every request with a header announcing a
// 99999999-byte body and then sends nothing; it stops with the test (at most 60 s).
class StallingServer {
 public:
  StallingServer() {
    listen_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    if (::bind(listen_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        ::listen(listen_, 8) != 0 ||
        ::getsockname(listen_, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
      throw std::runtime_error("StallingServer: cannot listen on 127.0.0.1");
    }
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { serve(); });
  }
  ~StallingServer() {
    stop_ = true;
    thread_.join();
    for (int fd : clients_) ::close(fd);
    ::close(listen_);
  }
  int port() const { return port_; }

 private:
  void serve() {
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!stop_ && std::chrono::steady_clock::now() < end) {
      pollfd p{listen_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      const int c = ::accept4(listen_, nullptr, nullptr, SOCK_CLOEXEC);
      if (c < 0) continue;
      clients_.push_back(c);
      char buf[4096];
      pollfd q{c, POLLIN, 0};
      std::string request;
      if (::poll(&q, 1, 2000) > 0) {
        const ssize_t n = ::read(c, buf, sizeof buf);
        if (n > 0) request.assign(buf, static_cast<std::size_t>(n));
      }
      std::string cseq = "1";
      const auto at = request.find("CSeq:");
      if (at != std::string::npos) {
        cseq = request.substr(at + 5, request.find('\r', at) - at - 5);
      }
      const std::string reply =
          "RTSP/1.0 200 OK\r\nCSeq:" + cseq + "\r\nContent-Length: 99999999\r\n\r\n";
      (void)::write(c, reply.data(), reply.size());
    }
  }
  int listen_ = -1, port_ = 0;
  std::atomic<bool> stop_{false};
  std::vector<int> clients_;
  std::thread thread_;
};

// T1: `capture --timeout 1` against such a server took 21 s (rtspsrc's own 20 s TCP timeout while
// the streams closed) and still said "within 1 s". The bound below (6 s for a 1 s timeout) is
// loose for a loaded machine and far below the 21 s it took.
TEST(HostileCamera, TheTimeoutBoundsTheWholeCaptureAgainstAStallingServer) {
  StallingServer server;
  KinovaCameraParams p = kinovaCameraParams("rtsp://127.0.0.1:" + std::to_string(server.port()));
  p.timeout_s = 1.0;
  const auto t0 = std::chrono::steady_clock::now();
  Status s;
  {
    KinovaCamera camera(p, makeSteadyClock());
    s = camera.bringUp();
    Capture shot;
    if (s) s = camera.capture(shot);
  }  // the streams are closed here too
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_FALSE(s);
  EXPECT_THAT(s.message, HasSubstr("within 1 s"));
  EXPECT_LT(seconds, 6.0) << s.message;
}

KinovaCameraParams serverParams(const palpate::testing::RtspTestServer& server) {
  KinovaCameraParams p = kinovaCameraParams(server.url());
  p.sync_tolerance_s = 0.5;
  return p;
}

// U4: `--frames 30` on a 5 fps stream said "no depth frame ... within 5 s" though 25 arrived.
TEST(HostileCamera, TooFewFramesInTheTimeoutSaysHowManyCameAndWhatToRaise) {
  const palpate::testing::BoxScene scene;
  palpate::testing::RtspTestServer server(scene, 5);
  KinovaCameraParams p = serverParams(server);
  p.frames = 30;
  p.timeout_s = 2.5;
  KinovaCamera camera(p, makeSteadyClock());
  Status s = camera.bringUp();
  Capture shot;
  if (s) s = camera.capture(shot);
  ASSERT_FALSE(s);
  EXPECT_THAT(s.message, HasSubstr("of the 30 depth frames asked for came from"));
  EXPECT_THAT(s.message, HasSubstr("raise the timeout (--timeout"));
  EXPECT_THAT(s.message, Not(HasSubstr("no depth frame")));
}

// U5: with a bad colour host and a good depth URL the advice named the depth host.
TEST(HostileCamera, TheAdviceNamesTheHostOfTheStreamThatFailed) {
  const palpate::testing::BoxScene scene;
  palpate::testing::RtspTestServer server(scene);
  KinovaCameraParams p = serverParams(server);
  p.color_url = "rtsp://127.0.0.3:9/color";  // loopback, where nothing listens
  p.timeout_s = 5.0;
  KinovaCamera camera(p, makeSteadyClock());
  Status s = camera.bringUp();
  Capture shot;
  if (s) s = camera.capture(shot);
  ASSERT_FALSE(s);
  EXPECT_THAT(s.message, HasSubstr("reachable at 127.0.0.3"));
  EXPECT_THAT(s.message, Not(HasSubstr("reachable at 127.0.0.1")));
}

// U5: a GRAY8 depth stream of the right size was told to "set the calibration's image size".
TEST(HostileCamera, ADepthStreamInAnotherFormatIsNotBlamedOnTheImageSize) {
  const palpate::testing::BoxScene scene;
  palpate::testing::RtspTestServer server(scene, 10, 0, /*gray8_depth=*/true);
  KinovaCamera camera(serverParams(server), makeSteadyClock());
  Status s = camera.bringUp();
  Capture shot;
  if (s) s = camera.capture(shot);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.code, FaultCode::kDeviceFault) << s.message;
  EXPECT_THAT(s.message, HasSubstr("are GRAY8 480 x 270, expected GRAY16_LE (Z16) 480 x 270"));
  EXPECT_THAT(s.message, HasSubstr("16-bit millimetres"));
  EXPECT_THAT(s.message, Not(HasSubstr("set the calibration's image size")));
  // Another size is still the calibration's.
  EXPECT_THAT(frameFormatProblem("rtsp://h/depth", true, "GRAY16_LE", true, 640, 480, 480, 270),
              HasSubstr("set the calibration's image size"));
}

}  // namespace
}  // namespace palpate::hw
