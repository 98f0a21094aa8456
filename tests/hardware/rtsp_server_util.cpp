#include "rtsp_server_util.h"

#include <gst/app/gstappsrc.h>
#include <gst/gst.h>
#include <gst/rtsp-server/rtsp-server.h>

#include <cmath>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace palpate::testing {

Surface castRay(const BoxScene& s, const Eigen::Vector3d& offset, double dx, double dy, double& z) {
  const Eigen::Vector3d d(dx, dy, 1.0);
  const Eigen::Vector3d lo = s.box_min + offset, hi = s.box_max + offset;
  double t_near = -1e300, t_far = 1e300;
  int near_axis = -1;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (0.0 < lo[a] || 0.0 > hi[a]) {
        t_near = 1e300;  // parallel to the slab and outside it
      }
      continue;
    }
    double t1 = lo[a] / d[a], t2 = hi[a] / d[a];
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > t_near) {
      t_near = t1;
      near_axis = a;
    }
    t_far = std::min(t_far, t2);
  }
  if (near_axis >= 0 && t_near <= t_far && t_near > 0) {
    z = t_near;
    return near_axis == 2 ? Surface::kBoxTop : Surface::kBoxSide;
  }
  z = s.table_z + offset.z();
  return Surface::kTable;
}

hw::DepthFrame renderDepth(const BoxScene& s) {
  const auto& k = s.calibration.depth;
  hw::DepthFrame f;
  f.width = k.width;
  f.height = k.height;
  f.mm.resize(static_cast<std::size_t>(k.width) * k.height);
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      double z = 0;
      castRay(s, Eigen::Vector3d::Zero(), (u - k.cx) / k.fx, (v - k.cy) / k.fy, z);
      f.mm[static_cast<std::size_t>(v) * k.width + u] =
          static_cast<std::uint16_t>(std::lround(z * 1000.0));
    }
  }
  return f;
}

hw::ColorFrame renderColor(const BoxScene& s) {
  const auto& k = s.calibration.color;
  const Eigen::Vector3d offset = s.calibration.depth_in_color;
  hw::ColorFrame f;
  f.width = k.width;
  f.height = k.height;
  f.rgb.resize(static_cast<std::size_t>(k.width) * k.height * 3);
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const double dx = (u - k.cx) / k.fx, dy = (v - k.cy) / k.fy;
      double z = 0;
      const Surface hit = castRay(s, offset, dx, dy, z);
      std::uint8_t* px = &f.rgb[(static_cast<std::size_t>(v) * k.width + u) * 3];
      if (hit == Surface::kBoxTop) {
        std::copy_n(s.top, 3, px);
      } else if (hit == Surface::kBoxSide) {
        std::copy_n(s.side, 3, px);
      } else {
        // 4 cm checker on the table, in the depth frame's x, y.
        const double x = dx * z - offset.x(), y = dy * z - offset.y();
        const bool light =
            ((static_cast<long>(std::floor(x / 0.04)) + static_cast<long>(std::floor(y / 0.04))) &
             1) != 0;
        px[0] = px[1] = px[2] = light ? 170 : 100;
      }
    }
  }
  return f;
}

namespace {

// One client's media: an appsrc fed with copies of a frame at the stream's rate.
struct Feed {
  std::vector<std::uint8_t> bytes;
  GstClockTime duration = 0;
  GstClockTime next = 0;
};

void onNeedData(GstElement* appsrc, guint, gpointer data) {
  auto* feed = static_cast<Feed*>(data);
  GstBuffer* buffer = gst_buffer_new_allocate(nullptr, feed->bytes.size(), nullptr);
  gst_buffer_fill(buffer, 0, feed->bytes.data(), feed->bytes.size());
  GST_BUFFER_PTS(buffer) = feed->next;
  GST_BUFFER_DURATION(buffer) = feed->duration;
  feed->next += feed->duration;
  gst_app_src_push_buffer(GST_APP_SRC(appsrc), buffer);
}

struct StreamSpec {
  std::vector<std::uint8_t> bytes;
  std::string caps;
  int fps = 10;
};

void onMediaConfigure(GstRTSPMediaFactory*, GstRTSPMedia* media, gpointer data) {
  const auto* spec = static_cast<const StreamSpec*>(data);
  GstElement* element = gst_rtsp_media_get_element(media);
  GstElement* appsrc = gst_bin_get_by_name_recurse_up(GST_BIN(element), "src");
  GstCaps* caps = gst_caps_from_string(spec->caps.c_str());
  g_object_set(appsrc, "caps", caps, "format", GST_FORMAT_TIME, nullptr);
  gst_caps_unref(caps);
  auto* feed = new Feed;
  feed->bytes = spec->bytes;
  feed->duration = gst_util_uint64_scale_int(1, GST_SECOND, spec->fps);
  g_object_set_data_full(G_OBJECT(media), "palpate-feed", feed,
                         [](gpointer p) { delete static_cast<Feed*>(p); });
  g_signal_connect(appsrc, "need-data", G_CALLBACK(onNeedData), feed);
  gst_object_unref(appsrc);
  gst_object_unref(element);
}

GstRTSPFilterResult removeClient(GstRTSPServer*, GstRTSPClient*, gpointer) {
  return GST_RTSP_FILTER_REMOVE;
}

}  // namespace

struct RtspTestServer::Impl {
  StreamSpec color, depth;
  GMainContext* context = nullptr;
  GMainLoop* loop = nullptr;
  GstRTSPServer* server = nullptr;
  guint source = 0;
  int port = 0;
  std::thread thread;
  bool running = false;
};

RtspTestServer::RtspTestServer(const BoxScene& scene, int fps, int port, bool gray8_depth)
    : impl_(std::make_unique<Impl>()) {
  static std::once_flag once;
  std::call_once(once, [] { gst_init(nullptr, nullptr); });
  const hw::DepthFrame d = renderDepth(scene);
  const hw::ColorFrame c = renderColor(scene);
  impl_->depth.bytes.resize(d.mm.size() * 2);
  for (std::size_t i = 0; i < d.mm.size(); ++i) {
    impl_->depth.bytes[2 * i] = static_cast<std::uint8_t>(d.mm[i] & 0xff);
    impl_->depth.bytes[2 * i + 1] = static_cast<std::uint8_t>(d.mm[i] >> 8);
  }
  if (gray8_depth) {
    impl_->depth.bytes.resize(d.mm.size());
    for (std::size_t i = 0; i < d.mm.size(); ++i) {
      impl_->depth.bytes[i] = static_cast<std::uint8_t>(d.mm[i] >> 2);
    }
  }
  impl_->color.bytes = c.rgb;
  const std::string rate = ",framerate=" + std::to_string(fps) + "/1";
  impl_->depth.caps = std::string("video/x-raw,format=") + (gray8_depth ? "GRAY8" : "GRAY16_LE") +
                      ",width=" + std::to_string(d.width) + ",height=" + std::to_string(d.height) +
                      rate;
  impl_->color.caps = "video/x-raw,format=RGB,width=" + std::to_string(c.width) +
                      ",height=" + std::to_string(c.height) + rate;
  impl_->depth.fps = impl_->color.fps = fps;

  impl_->context = g_main_context_new();
  impl_->loop = g_main_loop_new(impl_->context, FALSE);
  impl_->server = gst_rtsp_server_new();
  gst_rtsp_server_set_address(impl_->server, "127.0.0.1");
  gst_rtsp_server_set_service(impl_->server, std::to_string(port).c_str());
  GstRTSPMountPoints* mounts = gst_rtsp_server_get_mount_points(impl_->server);
  const std::pair<const char*, StreamSpec*> streams[] = {{"/color", &impl_->color},
                                                         {"/depth", &impl_->depth}};
  for (const auto& [path, spec] : streams) {
    GstRTSPMediaFactory* f = gst_rtsp_media_factory_new();
    const std::string launch =
        spec == &impl_->depth
            ? "( appsrc name=src ! rtpgstpay name=pay0 pt=96 )"
            : "( appsrc name=src ! videoconvert ! video/x-raw,format=I420 ! x264enc "
              "tune=zerolatency speed-preset=ultrafast key-int-max=10 ! "
              "video/x-h264,profile=constrained-baseline ! rtph264pay name=pay0 pt=96 "
              "config-interval=-1 )";
    gst_rtsp_media_factory_set_launch(f, launch.c_str());
    g_signal_connect(f, "media-configure", G_CALLBACK(onMediaConfigure), spec);
    gst_rtsp_mount_points_add_factory(mounts, path, f);  // takes the factory
  }
  g_object_unref(mounts);
  impl_->source = gst_rtsp_server_attach(impl_->server, impl_->context);
  if (impl_->source == 0) {
    g_object_unref(impl_->server);
    g_main_loop_unref(impl_->loop);
    g_main_context_unref(impl_->context);
    throw std::runtime_error("RtspTestServer: cannot listen on 127.0.0.1:" + std::to_string(port));
  }
  impl_->port = gst_rtsp_server_get_bound_port(impl_->server);
  impl_->running = true;
  GMainLoop* loop = impl_->loop;
  impl_->thread = std::thread([loop] { g_main_loop_run(loop); });
}

RtspTestServer::~RtspTestServer() { stop(); }

int RtspTestServer::port() const { return impl_->port; }

void RtspTestServer::stop() {
  if (!impl_->running) return;
  impl_->running = false;
  // Quit from inside the loop: a quit before the thread has entered g_main_loop_run is lost.
  GSource* quit = g_idle_source_new();
  g_source_set_callback(
      quit,
      [](gpointer loop) {
        g_main_loop_quit(static_cast<GMainLoop*>(loop));
        return G_SOURCE_REMOVE;
      },
      impl_->loop, nullptr);
  g_source_attach(quit, impl_->context);
  g_source_unref(quit);
  impl_->thread.join();
  GSource* src = g_main_context_find_source_by_id(impl_->context, impl_->source);
  if (src) g_source_destroy(src);
  gst_rtsp_server_client_filter(impl_->server, &removeClient, nullptr);
  g_object_unref(impl_->server);
  // Let the clients' and the media's pending sources run down before the context goes.
  while (g_main_context_iteration(impl_->context, FALSE)) {
  }
  g_main_loop_unref(impl_->loop);
  g_main_context_unref(impl_->context);
}

}  // namespace palpate::testing
