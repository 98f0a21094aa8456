#include "palpate/hardware/kinova_camera.h"

#include <gst/app/gstappsink.h>
#include <gst/gst.h>
#include <gst/video/video.h>

#include <cmath>
#include <deque>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>

#include "palpate/core/error.h"
#include "palpate/core/version.h"

namespace palpate::hw {

namespace {

constexpr std::size_t kColorHistory = 8;  // colour frames kept to match a depth frame in time
constexpr std::size_t kDepthHistory = 100;

bool initGstreamer(std::string& error) {
  static std::once_flag once;
  static bool ok = false;
  static std::string message;
  std::call_once(once, [] {
    GError* err = nullptr;
    ok = gst_init_check(nullptr, nullptr, &err);
    if (!ok) message = err ? err->message : "gst_init_check failed";
    if (err) g_error_free(err);
  });
  error = message;
  return ok;
}

std::string hostOf(const std::string& url) {
  std::string rest = url.rfind("rtsp://", 0) == 0 ? url.substr(7) : url;
  return rest.substr(0, rest.find_first_of(":/"));
}

// What a stream fault means to the operator, with the remedy.
std::string remedy(const std::string& url) {
  return "check that the arm is powered and reachable at " + hostOf(url) +
         " (the vision module streams from the arm's base, RTSP port 554), that the URL is "
         "right, and that no more than one other client reads the stream (the device serves two)";
}

}  // namespace

std::string frameFormatProblem(const std::string& url, bool depth, const std::string& format,
                               bool format_ok, int width, int height, int want_width,
                               int want_height) {
  const bool size_ok = width == want_width && height == want_height;
  if (format_ok && size_ok) return "";
  std::ostringstream os;
  os << "frames from " << url << " are " << format << " " << width << " x " << height
     << ", expected " << (depth ? "GRAY16_LE (Z16)" : "RGB") << " " << want_width << " x "
     << want_height;
  if (!format_ok) {
    os << (depth ? " (the depth stream must carry 16-bit millimetres: check that the URL is the "
                   "depth stream and that the vision module's depth format is Z16)"
                 : " (check that the URL is the colour stream)");
  } else {
    os << " (set the calibration's image size to the stream's)";
  }
  return os.str();
}

DepthFrame averageDepth(const std::vector<DepthFrame>& frames) {
  if (frames.empty()) throw Error("averageDepth: no depth frame");
  DepthFrame out = frames.back();
  for (std::size_t i = 0; i < out.mm.size(); ++i) {
    double sum = 0;
    bool missing = false;
    for (const auto& f : frames) {
      if (f.width != out.width || f.height != out.height) {
        throw Error("averageDepth: depth frames of different sizes");
      }
      if (f.mm[i] == 0) missing = true;
      sum += f.mm[i];
    }
    out.mm[i] = missing ? 0 : static_cast<std::uint16_t>(std::lround(sum / frames.size()));
  }
  return out;
}

CloudPtr registerDepthToColor(const DepthFrame& depth, const ColorFrame& color,
                              const CameraCalibration& cal) {
  const auto& d = cal.depth;
  const auto& c = cal.color;
  if (depth.width != d.width || depth.height != d.height ||
      depth.mm.size() != static_cast<std::size_t>(d.width) * d.height) {
    throw Error("registration: the depth frame is " + std::to_string(depth.width) + " x " +
                std::to_string(depth.height) + " but the calibration is for " +
                std::to_string(d.width) + " x " + std::to_string(d.height));
  }
  if (color.width != c.width || color.height != c.height ||
      color.rgb.size() != static_cast<std::size_t>(c.width) * c.height * 3) {
    throw Error("registration: the colour frame is " + std::to_string(color.width) + " x " +
                std::to_string(color.height) + " but the calibration is for " +
                std::to_string(c.width) + " x " + std::to_string(c.height));
  }
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  auto cloud = std::make_shared<Cloud>();
  cloud->width = static_cast<std::uint32_t>(d.width);
  cloud->height = static_cast<std::uint32_t>(d.height);
  cloud->is_dense = false;
  cloud->points.resize(static_cast<std::size_t>(d.width) * d.height);
  for (int v = 0; v < d.height; ++v) {
    for (int u = 0; u < d.width; ++u) {
      PointT& p = cloud->points[static_cast<std::size_t>(v) * d.width + u];
      p.normal_x = p.normal_y = p.normal_z = p.curvature = kNaN;
      const double z = 0.001 * depth.mm[static_cast<std::size_t>(v) * d.width + u];
      if (!(z >= cal.min_range && z <= cal.max_range)) {
        p.x = p.y = p.z = kNaN;
        p.r = p.g = p.b = 0;
        continue;
      }
      const Eigen::Vector2d ray = d.ray(u, v);
      const Eigen::Vector3d pd(ray.x() * z, ray.y() * z, z);
      p.x = static_cast<float>(pd.x());
      p.y = static_cast<float>(pd.y());
      p.z = static_cast<float>(pd.z());
      const Eigen::Vector3d pc = pd + cal.depth_in_color;
      p.r = p.g = p.b = 0;
      if (pc.z() <= 0) continue;
      const Eigen::Vector2d at = c.project(pc);
      if (!at.allFinite()) continue;
      const long uc = std::lround(at.x());
      const long vc = std::lround(at.y());
      if (uc < 0 || vc < 0 || uc >= c.width || vc >= c.height) continue;
      const std::uint8_t* px = &color.rgb[(static_cast<std::size_t>(vc) * c.width + uc) * 3];
      p.r = px[0];
      p.g = px[1];
      p.b = px[2];
    }
  }
  return cloud;
}

// Both pipelines and what their appsinks have delivered. The appsink callbacks run on
// GStreamer's streaming threads; everything they touch is under `mutex`.
struct KinovaCamera::Streams {
  struct Stream {
    std::string url;
    bool depth = false;
    GstElement* pipeline = nullptr;
    GstBus* bus = nullptr;
    Streams* owner = nullptr;
  };
  Stream color, depth;
  ClockPtr clock;
  CameraCalibration calibration;
  std::mutex mutex;
  std::deque<ColorFrame> colors;
  std::deque<DepthFrame> depths;
  std::uint64_t depth_count = 0;  // depth frames received since the streams opened
  std::string format_error;       // set by a callback that got a frame it cannot use

  ~Streams() {
    for (Stream* s : {&color, &depth}) {
      if (s->pipeline) {
        gst_element_set_state(s->pipeline, GST_STATE_NULL);
        gst_object_unref(s->bus);
        gst_object_unref(s->pipeline);
      }
    }
  }

  static GstFlowReturn onSample(GstAppSink* sink, gpointer data) {
    auto* stream = static_cast<Stream*>(data);
    GstSample* sample = gst_app_sink_pull_sample(sink);
    if (!sample) return GST_FLOW_OK;
    stream->owner->take(*stream, sample);
    gst_sample_unref(sample);
    return GST_FLOW_OK;
  }

  void take(const Stream& stream, GstSample* sample) {
    const TimePoint stamp = clock->now();
    GstCaps* caps = gst_sample_get_caps(sample);
    GstBuffer* buffer = gst_sample_get_buffer(sample);
    GstVideoInfo info;
    std::ostringstream problem;
    if (!caps || !buffer || !gst_video_info_from_caps(&info, caps)) {
      gchar* text = caps ? gst_caps_to_string(caps) : nullptr;
      problem << "frames from " << stream.url << " are not raw video (caps "
              << (text ? text : "none") << ")";
      g_free(text);
    } else {
      const GstVideoFormat want = stream.depth ? GST_VIDEO_FORMAT_GRAY16_LE : GST_VIDEO_FORMAT_RGB;
      const int w = stream.depth ? calibration.depth.width : calibration.color.width;
      const int h = stream.depth ? calibration.depth.height : calibration.color.height;
      problem << frameFormatProblem(
          stream.url, stream.depth, gst_video_format_to_string(GST_VIDEO_INFO_FORMAT(&info)),
          GST_VIDEO_INFO_FORMAT(&info) == want, GST_VIDEO_INFO_WIDTH(&info),
          GST_VIDEO_INFO_HEIGHT(&info), w, h);
    }
    if (!problem.str().empty()) {
      std::lock_guard<std::mutex> lock(mutex);
      if (format_error.empty()) format_error = problem.str();
      return;
    }
    GstMapInfo map;
    if (!gst_buffer_map(buffer, &map, GST_MAP_READ)) return;
    const int w = GST_VIDEO_INFO_WIDTH(&info), h = GST_VIDEO_INFO_HEIGHT(&info);
    const int stride = GST_VIDEO_INFO_PLANE_STRIDE(&info, 0);
    const std::size_t row_bytes = static_cast<std::size_t>(w) * (stream.depth ? 2 : 3);
    const bool complete = map.size >= static_cast<std::size_t>(stride) * (h - 1) + row_bytes;
    if (complete && stream.depth) {
      DepthFrame f;
      f.width = w;
      f.height = h;
      f.stamp = stamp;
      f.mm.resize(static_cast<std::size_t>(w) * h);
      for (int v = 0; v < h; ++v) {
        const std::uint8_t* row = map.data + static_cast<std::size_t>(v) * stride;
        for (int u = 0; u < w; ++u) {
          f.mm[static_cast<std::size_t>(v) * w + u] =
              static_cast<std::uint16_t>(row[2 * u] | (row[2 * u + 1] << 8));
        }
      }
      std::lock_guard<std::mutex> lock(mutex);
      depths.push_back(std::move(f));
      if (depths.size() > kDepthHistory) depths.pop_front();
      ++depth_count;
    } else if (complete) {
      ColorFrame f;
      f.width = w;
      f.height = h;
      f.stamp = stamp;
      f.rgb.resize(static_cast<std::size_t>(w) * h * 3);
      for (int v = 0; v < h; ++v) {
        std::copy_n(map.data + static_cast<std::size_t>(v) * stride, row_bytes,
                    f.rgb.data() + static_cast<std::size_t>(v) * row_bytes);
      }
      std::lock_guard<std::mutex> lock(mutex);
      colors.push_back(std::move(f));
      if (colors.size() > kColorHistory) colors.pop_front();
    }
    gst_buffer_unmap(buffer, &map);
  }

  // The first error or end-of-stream on either bus, "" when there is none; `url` is set to the
  // URL of the stream that failed.
  std::string busError(std::string* url = nullptr) {
    for (Stream* s : {&color, &depth}) {
      GstMessage* msg = gst_bus_pop_filtered(
          s->bus, static_cast<GstMessageType>(GST_MESSAGE_ERROR | GST_MESSAGE_EOS));
      if (!msg) continue;
      std::string text;
      if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_EOS) {
        text = "the server ended the stream " + s->url;
      } else {
        GError* err = nullptr;
        gchar* debug = nullptr;
        gst_message_parse_error(msg, &err, &debug);
        std::string why = err ? err->message : "unknown error";
        while (!why.empty() && (why.back() == '.' || why.back() == ' ')) why.pop_back();
        text = "the stream " + s->url + " failed: " + why;
        if (err) g_error_free(err);
        g_free(debug);
      }
      gst_message_unref(msg);
      if (url) *url = s->url;
      return text;
    }
    return {};
  }
};

KinovaCamera::KinovaCamera(KinovaCameraParams params, ClockPtr clock)
    : DepthCamera("kinova_camera", std::move(clock)), params_(std::move(params)) {
  params_.validate();
}

KinovaCamera::~KinovaCamera() { close(); }

Status KinovaCamera::onConfigure() {
  std::string error;
  if (!initGstreamer(error)) {
    return Status::fail(FaultCode::kInternal, name() + ": GStreamer does not start (" + error +
                                                  "); install the packages scripts/setup lists");
  }
  for (const char* element :
       {"rtspsrc", "rtph264depay", "avdec_h264", "videoconvert", "rtpgstdepay", "appsink"}) {
    GstElementFactory* f = gst_element_factory_find(element);
    if (!f) {
      return Status::fail(FaultCode::kInternal,
                          name() + ": the GStreamer element '" + element +
                              "' is missing; install gstreamer1.0-plugins-base, -good, -bad "
                              "and -libav (scripts/setup)");
    }
    gst_object_unref(f);
  }
  return {};
}

Status KinovaCamera::onActivate() { return open(); }

Status KinovaCamera::onDeactivate() {
  close();
  return {};
}

void KinovaCamera::onError() { close(); }

void KinovaCamera::close() { streams_.reset(); }

Status KinovaCamera::open() {
  close();
  auto s = std::make_unique<Streams>();
  s->clock = clock();
  s->calibration = params_.calibration;
  s->color.url = params_.color_url;
  s->depth.url = params_.depth_url;
  s->depth.depth = true;
  std::string protocols;
  if (params_.transport == "tcp") protocols = " protocols=tcp";
  if (params_.transport == "udp") protocols = " protocols=udp";
  const std::string sink = " ! appsink name=sink max-buffers=2 drop=true sync=false";
  const std::string src =
      "rtspsrc latency=" + std::to_string(params_.latency_ms) + protocols + " name=src";
  const std::string color_desc =
      src + " ! rtph264depay ! avdec_h264 ! videoconvert ! video/x-raw,format=RGB" + sink;
  const std::string depth_desc = src + " ! rtpgstdepay" + sink;
  for (Streams::Stream* st : {&s->color, &s->depth}) {
    st->owner = s.get();
    GError* err = nullptr;
    GstElement* pipeline = gst_parse_launch((st->depth ? depth_desc : color_desc).c_str(), &err);
    if (!pipeline || err) {
      const std::string what = err ? err->message : "unknown error";
      if (err) g_error_free(err);
      if (pipeline) gst_object_unref(pipeline);
      return Status::fail(FaultCode::kInternal,
                          name() + ": cannot build the pipeline for " + st->url + ": " + what +
                              "; install the GStreamer plugins scripts/setup lists");
    }
    st->pipeline = pipeline;
    st->bus = gst_element_get_bus(pipeline);
    GstElement* rtsp = gst_bin_get_by_name(GST_BIN(pipeline), "src");
    // rtspsrc waits 20 s for a TCP read by default (a server that announces a long body and
    // stalls): bound each wait by the capture's timeout, so that closing the streams after a
    // timeout does not wait longer than the capture did (docs/camera.md "Faults").
    const auto wait_us = static_cast<guint64>(params_.timeout_s * 1e6);
    g_object_set(rtsp, "location", st->url.c_str(), "tcp-timeout", wait_us, nullptr);
    gst_object_unref(rtsp);
    GstElement* appsink = gst_bin_get_by_name(GST_BIN(pipeline), "sink");
    GstAppSinkCallbacks callbacks{};
    callbacks.new_sample = &Streams::onSample;
    gst_app_sink_set_callbacks(GST_APP_SINK(appsink), &callbacks, st, nullptr);
    gst_object_unref(appsink);
  }
  for (Streams::Stream* st : {&s->color, &s->depth}) {
    if (gst_element_set_state(st->pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
      std::string detail = s->busError();
      return Status::fail(FaultCode::kCommunication,
                          name() + ": cannot open " + st->url +
                              (detail.empty() ? "" : " (" + detail + ")") + "; " + remedy(st->url));
    }
  }
  streams_ = std::move(s);
  return {};
}

Status KinovaCamera::capture(Capture& out) {
  if (Status s = requireActive("capture"); !s) return s;
  // A fault closed the streams: reconnect now (the device forgets a reader that went away).
  if (!streams_) {
    if (Status s = open(); !s) return s;
  }
  Streams& s = *streams_;
  const auto failWith = [&](FaultCode code, const std::string& message) {
    close();
    return Status::fail(code, name() + ": " + message);
  };
  const Duration timeout = fromSeconds(params_.timeout_s);
  const TimePoint start = clock()->now();
  std::uint64_t first;
  {
    std::lock_guard<std::mutex> lock(s.mutex);
    first = s.depth_count;
  }
  std::vector<DepthFrame> depths;
  std::optional<ColorFrame> color;
  const Duration tolerance = fromSeconds(params_.sync_tolerance_s);
  for (;;) {
    std::string failed_url;
    if (std::string e = s.busError(&failed_url); !e.empty()) {
      return failWith(FaultCode::kCommunication,
                      e + "; " + remedy(failed_url) + " (the next capture reconnects)");
    }
    std::string format_error;
    {
      // (failWith closes the streams, which waits for the callbacks: never under the lock.)
      std::lock_guard<std::mutex> lock(s.mutex);
      format_error = s.format_error;
    }
    if (!format_error.empty()) {
      return failWith(FaultCode::kDeviceFault, "wrong frame format: " + format_error);
    }
    {
      std::lock_guard<std::mutex> lock(s.mutex);
      const std::uint64_t fresh = s.depth_count - first;
      if (depths.empty() && fresh >= static_cast<std::uint64_t>(params_.frames)) {
        const std::size_t n = std::min<std::size_t>(params_.frames, s.depths.size());
        depths.assign(s.depths.end() - static_cast<std::ptrdiff_t>(n), s.depths.end());
      }
      if (!depths.empty()) {
        // The colour frame nearest in time to the last depth frame.
        const TimePoint t = depths.back().stamp;
        const ColorFrame* best = nullptr;
        for (const auto& c : s.colors) {
          if (!best || std::abs((c.stamp - t).count()) < std::abs((best->stamp - t).count())) {
            best = &c;
          }
        }
        // Chosen once a colour frame at or after the depth frame is in (the nearest may still be
        // on its way before that), or the tolerance has passed.
        const bool later = !s.colors.empty() && s.colors.back().stamp >= t;
        const bool settled = later || clock()->now() - t > tolerance;
        if (best && settled && std::abs((best->stamp - t).count()) <= tolerance.count()) {
          color = *best;
        }
      }
    }
    if (color) break;
    if (clock()->now() - start > timeout) {
      std::ostringstream os;
      os.precision(3);
      std::uint64_t arrived = 0;
      {
        std::lock_guard<std::mutex> lock(s.mutex);
        arrived = s.depth_count - first;
      }
      if (depths.empty() && arrived > 0) {
        os << "only " << arrived << " of the " << params_.frames << " depth frames asked for came "
           << "from " << params_.depth_url << " within " << params_.timeout_s << " s (about "
           << arrived / params_.timeout_s << " per second); raise the timeout (--timeout, the "
           << "camera section's timeout_s) to at least "
           << std::ceil(1.5 * params_.frames * params_.timeout_s / arrived)
           << " s, or ask for fewer frames";
      } else if (depths.empty()) {
        os << "no depth frame from " << params_.depth_url << " within " << params_.timeout_s
           << " s; " << remedy(params_.depth_url);
      } else {
        os << "no colour frame from " << params_.color_url << " within " << params_.sync_tolerance_s
           << " s of the depth frame (waited " << params_.timeout_s << " s); "
           << remedy(params_.color_url);
      }
      return failWith(FaultCode::kTimeout, os.str() + " (the next capture reconnects)");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  last_depth_ = averageDepth(depths);
  last_color_ = std::move(*color);
  try {
    out.cloud = registerDepthToColor(last_depth_, last_color_, params_.calibration);
  } catch (const Error& e) {
    return failWith(FaultCode::kDeviceFault, std::string("wrong frame format: ") + e.what());
  }
  out.base_from_camera = params_.base_from_camera;
  out.stamp = last_depth_.stamp;
  out.source = params_.depth_url;
  return {};
}

CameraFile cameraFileOf(const KinovaCamera& camera, const Capture& shot) {
  const KinovaCameraParams& p = camera.params();
  CameraFile f;
  f.software = std::string("palpate ") + kVersion;
  f.calibration = p.calibration;
  f.color_url = p.color_url;
  f.depth_url = p.depth_url;
  f.frames = p.frames;
  f.base_from_camera = shot.base_from_camera;
  f.depth_stamp_s = toSeconds(camera.lastDepth().stamp.time_since_epoch());
  f.color_stamp_s = toSeconds(camera.lastColor().stamp.time_since_epoch());
  if (shot.cloud) {
    f.points = shot.cloud->size();
    f.finite_points = countFinite(*shot.cloud);
  }
  return f;
}

}  // namespace palpate::hw
