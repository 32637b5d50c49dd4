/*
 * rmrl_gts.hpp: a header-only C++17 wrapper over the C ABI of librmrl_gts
 * (rmrl_gts.h). Written by hand; tests/cpp/wrapper.cpp calls every member.
 *
 *   rmrl_gts::Engine engine(rmrl_gts::default_config());    // throws rmrl_gts::Error
 *   // or any box of 1 to 3 axes: RmrlGtsBoxConfig box = rmrl_gts::default_box_config(); ...
 *   for (uint32_t epoch = 0; epoch < engine.config().n_epoch; ++epoch) {
 *       std::vector<double> tasks = engine.next_tasks(epoch);  // dim doubles a task
 *       std::vector<double> scores = train_and_score(tasks);   // one score a task
 *       engine.record(epoch, tasks, scores);
 *   }
 *
 * An Engine owns its engine: move-only, freed by its destructor. Every call
 * that can be refused throws rmrl_gts::Error (the status and its message), or,
 * in the overload that takes a std::error_code&, sets it and returns; either
 * way a refused call leaves the engine as it was. Threads: as rmrl_gts.h says,
 * one thread at a time per engine.
 */
#ifndef RMRL_GTS_HPP
#define RMRL_GTS_HPP

#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "rmrl_gts.h"

namespace rmrl_gts {

/* The error category of librmrl_gts's status codes; messages are rmrl_gts_status_str's. */
class StatusCategory final : public std::error_category {
 public:
  const char *name() const noexcept override { return "rmrl_gts"; }
  std::string message(int code) const override { return rmrl_gts_status_str(static_cast<int32_t>(code)); }
};

inline const std::error_category &status_category() noexcept {
  static const StatusCategory category;
  return category;
}

inline std::error_code make_error_code(RmrlGtsStatus status) noexcept {
  return {static_cast<int>(status), status_category()};
}

/* What every refused call throws: its status code and message. */
class Error : public std::runtime_error {
 public:
  explicit Error(RmrlGtsStatus status)
      : std::runtime_error(std::string("rmrl_gts: ") + rmrl_gts_status_str(static_cast<int32_t>(status))), status_(status) {}
  RmrlGtsStatus status() const noexcept { return status_; }
  std::error_code code() const noexcept { return make_error_code(status_); }

 private:
  RmrlGtsStatus status_;
};

namespace detail {
inline void check(RmrlGtsStatus status) {
  if (status != RMRL_GTS_OK) throw Error(status);
}
inline bool check(RmrlGtsStatus status, std::error_code &ec) noexcept {
  ec = status == RMRL_GTS_OK ? std::error_code() : make_error_code(status);
  return status == RMRL_GTS_OK;
}
}  // namespace detail

/* The paper's defaults: v in [0, 3], RMRL-GTS, N = 40 (rmrl_gts_config_default). */
inline RmrlGtsConfig default_config() {
  RmrlGtsConfig config{};
  detail::check(rmrl_gts_config_default(&config));
  return config;
}

/* The same as a box (rmrl_gts_box_config_default): one axis [0, 3], easy point 0,
 * scale 1, the natural spline; set dim, low, high, easy, scale, bin_width per axis. */
inline RmrlGtsBoxConfig default_box_config() {
  RmrlGtsBoxConfig config{};
  detail::check(rmrl_gts_box_config_default(&config));
  return config;
}

/* The library's version, e.g. "0.1.0"; RMRL_GTS_VERSION_STRING is the header's. */
inline const char *version() noexcept { return rmrl_gts_version(); }

/* Bins per axis (1 past the dimension) and the task dimension. */
struct Shape {
  std::size_t dim;
  std::size_t bins_x;
  std::size_t bins_y;
  std::size_t bins_z;
};

class Engine {
 public:
  /* A new engine of `config`; throws Error for a refused configuration. */
  explicit Engine(const RmrlGtsConfig &config) { detail::check(rmrl_gts_new(&config, &engine_)); }

  /* The non-throwing constructor: an empty Engine (valid() false) with `ec` set on refusal. */
  Engine(const RmrlGtsConfig &config, std::error_code &ec) noexcept { detail::check(rmrl_gts_new(&config, &engine_), ec); }

  /* An engine inside caller memory, without allocation: `size` bytes (at least
   * size_for(config)) aligned to alignment(). The memory must outlive the Engine,
   * which then frees nothing. */
  Engine(void *memory, std::size_t size, const RmrlGtsConfig &config) : owned_(false) {
    detail::check(rmrl_gts_init(memory, size, &config, &engine_));
  }

  /* The same three for a box configuration (SPEC §9). */
  explicit Engine(const RmrlGtsBoxConfig &config) { detail::check(rmrl_gts_box_new(&config, &engine_)); }
  Engine(const RmrlGtsBoxConfig &config, std::error_code &ec) noexcept { detail::check(rmrl_gts_box_new(&config, &engine_), ec); }
  Engine(void *memory, std::size_t size, const RmrlGtsBoxConfig &config) : owned_(false) {
    detail::check(rmrl_gts_box_init(memory, size, &config, &engine_));
  }

  /* The bytes and the alignment of caller memory an engine of `config` needs. */
  static std::size_t size_for(const RmrlGtsConfig &config) {
    std::size_t size = 0;
    detail::check(rmrl_gts_engine_size_for(&config, &size));
    return size;
  }
  static std::size_t size_for(const RmrlGtsBoxConfig &config) {
    std::size_t size = 0;
    detail::check(rmrl_gts_box_engine_size_for(&config, &size));
    return size;
  }
  static std::size_t alignment() noexcept { return rmrl_gts_engine_align(); }

  Engine(const Engine &) = delete;
  Engine &operator=(const Engine &) = delete;
  Engine(Engine &&other) noexcept : engine_(std::exchange(other.engine_, nullptr)), owned_(other.owned_) {}
  Engine &operator=(Engine &&other) noexcept {
    if (this != &other) {
      release();
      engine_ = std::exchange(other.engine_, nullptr);
      owned_ = other.owned_;
    }
    return *this;
  }
  ~Engine() { release(); }

  /* Whether this Engine owns an engine (false once moved from, or after a refused construction). */
  bool valid() const noexcept { return engine_ != nullptr; }
  /* The C handle, for calls the wrapper does not cover; still owned by this Engine. */
  RmrlGtsEngine *handle() const noexcept { return engine_; }

  /* The paper-space view of the configuration (space_kind RMRL_GTS_SPACE_BOX for a box). */
  RmrlGtsConfig config() const {
    RmrlGtsConfig out{};
    detail::check(rmrl_gts_get_config(engine_, &out));
    return out;
  }

  /* The whole configuration as a box, with its interpolation: every engine has one. */
  RmrlGtsBoxConfig box_config() const {
    RmrlGtsBoxConfig out{};
    detail::check(rmrl_gts_get_box_config(engine_, &out));
    return out;
  }

  Shape shape() const {
    Shape s{};
    std::array<std::size_t, RMRL_GTS_MAX_DIM> bins{};
    detail::check(rmrl_gts_bins_per_axis(engine_, &s.dim, bins.data()));
    s.bins_x = bins[0];
    s.bins_y = bins[1];
    s.bins_z = bins[2];
    return s;
  }

  /* The epoch the next call is for. */
  std::uint32_t epoch() const {
    std::uint32_t out = 0;
    detail::check(rmrl_gts_epoch(engine_, &out));
    return out;
  }

  /* Epoch `epoch`'s tasks, `dim` doubles each (x, y, z in order). */
  std::vector<double> next_tasks(std::uint32_t epoch) {
    std::vector<double> tasks(static_cast<std::size_t>(RMRL_GTS_MAX_TASKS) * shape().dim);
    std::size_t count = 0;
    detail::check(rmrl_gts_next_tasks(engine_, epoch, tasks.data(), RMRL_GTS_MAX_TASKS, &count));
    tasks.resize(count * shape().dim);
    return tasks;
  }

  /* The same into the caller's buffer of `capacity` tasks (`dim` doubles each); returns the count. */
  std::size_t next_tasks(std::uint32_t epoch, double *tasks, std::size_t capacity) {
    std::size_t count = 0;
    detail::check(rmrl_gts_next_tasks(engine_, epoch, tasks, capacity, &count));
    return count;
  }
  std::size_t next_tasks(std::uint32_t epoch, double *tasks, std::size_t capacity, std::error_code &ec) noexcept {
    std::size_t count = 0;
    detail::check(rmrl_gts_next_tasks(engine_, epoch, tasks, capacity, &count), ec);
    return count;
  }

  /* Records `tasks` (`dim` doubles each) and one score a task for epoch `epoch`. */
  void record(std::uint32_t epoch, const std::vector<double> &tasks, const std::vector<double> &scores) {
    std::error_code ec;
    record(epoch, tasks, scores, ec);
    if (ec) throw Error(static_cast<RmrlGtsStatus>(ec.value()));
  }
  void record(std::uint32_t epoch, const std::vector<double> &tasks, const std::vector<double> &scores, std::error_code &ec) noexcept {
    std::size_t dim = 0, bins_x = 0, bins_y = 0;
    if (!detail::check(rmrl_gts_shape(engine_, &dim, &bins_x, &bins_y), ec)) return;  // dim of any box
    if (tasks.size() != scores.size() * dim) {
      ec = make_error_code(RMRL_GTS_ERR_LENGTH_MISMATCH);
      return;
    }
    detail::check(rmrl_gts_record(engine_, epoch, tasks.data(), scores.data(), scores.size()), ec);
  }

  /* Approach I's regions in force. */
  RmrlGtsRegions regions() const {
    RmrlGtsRegions out{};
    detail::check(rmrl_gts_regions(engine_, &out));
    return out;
  }

  /* Per-bin values, bin order ix + nx·(iy + ny·iz). */
  std::vector<double> bin_difficulty() const { return per_bin(rmrl_gts_bin_difficulty); }
  std::vector<double> f() const { return per_bin(rmrl_gts_f); }
  std::vector<double> f_bar() const { return per_bin(rmrl_gts_f_bar); }
  /* p restricted to `region`, an RMRL_GTS_REGION_* code. */
  std::vector<double> p(std::int32_t region = RMRL_GTS_REGION_ALL) const {
    std::vector<double> out(bins());
    std::size_t count = 0;
    detail::check(rmrl_gts_p(engine_, region, out.data(), out.size(), &count));
    out.resize(count);
    return out;
  }

  /* The engine's whole state as bytes, and back (a refused snapshot changes nothing). */
  std::vector<std::uint8_t> save() const {
    std::size_t len = 0;
    detail::check(rmrl_gts_snapshot_len(engine_, &len));
    std::vector<std::uint8_t> out(len);
    detail::check(rmrl_gts_save(engine_, out.data(), out.size(), &len));
    out.resize(len);
    return out;
  }
  void restore(const std::vector<std::uint8_t> &snapshot) { detail::check(rmrl_gts_restore(engine_, snapshot.data(), snapshot.size())); }
  void restore(const std::vector<std::uint8_t> &snapshot, std::error_code &ec) noexcept {
    detail::check(rmrl_gts_restore(engine_, snapshot.data(), snapshot.size()), ec);
  }

 private:
  void release() noexcept {
    if (owned_) rmrl_gts_free(engine_);
    engine_ = nullptr;
  }
  std::size_t bins() const {
    Shape s = shape();
    return s.bins_x * s.bins_y * s.bins_z;
  }
  std::vector<double> per_bin(RmrlGtsStatus (*query)(const RmrlGtsEngine *, double *, std::size_t, std::size_t *)) const {
    std::vector<double> out(bins());
    std::size_t count = 0;
    detail::check(query(engine_, out.data(), out.size(), &count));
    out.resize(count);
    return out;
  }

  RmrlGtsEngine *engine_ = nullptr;
  /* Made by rmrl_gts_new (freed here), not by rmrl_gts_init in caller memory. */
  bool owned_ = true;
};

}  // namespace rmrl_gts

#endif  // RMRL_GTS_HPP
