// A C++17 trainer's view of librmrl_gts: an RAII handle, exceptions for
// status codes, a short curriculum on a symmetric 1D box, and the split of
// T_middle draws between the two sides of 0.
#include "rmrl_gts.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

void check(int32_t status) {
    if (status != RMRL_GTS_OK) throw std::runtime_error(rmrl_gts_status_str(status));
}

struct EngineDeleter {
    void operator()(RmrlGtsEngine* e) const noexcept { rmrl_gts_free(e); }
};
using Engine = std::unique_ptr<RmrlGtsEngine, EngineDeleter>;

Engine make_engine(const RmrlGtsConfig& config) {
    RmrlGtsEngine* raw = nullptr;
    check(rmrl_gts_new(&config, &raw));
    return Engine(raw);
}

int passed = 0, failed = 0;
void expect(bool ok, const char* what) {
    if (ok) {
        ++passed;
    } else {
        ++failed;
        std::fprintf(stderr, "check failed: %s\n", what);
    }
}

}  // namespace

int main() {
    RmrlGtsConfig config{};
    check(rmrl_gts_config_default(&config));
    config.space_kind = RMRL_GTS_SPACE_SYMMETRIC_1D;
    config.tau_min = -3.0;
    config.tasks_per_epoch = 20;
    Engine engine = make_engine(config);

    std::vector<double> tasks(RMRL_GTS_MAX_TASKS), scores(RMRL_GTS_MAX_TASKS);
    for (uint32_t epoch = 0; epoch < 30; ++epoch) {
        size_t n = 0;
        check(rmrl_gts_next_tasks(engine.get(), epoch, tasks.data(), tasks.size(), &n));
        expect(n == 20, "twenty tasks per epoch");
        if (epoch > 0) {
            int positive = 0;
            for (size_t i = 10; i < n; ++i) positive += tasks[i] >= 0.0;
            expect(positive == 5, "T_middle draws split equally between the sides");
        }
        for (size_t i = 0; i < n; ++i) scores[i] = -std::fabs(tasks[i]);
        check(rmrl_gts_record(engine.get(), epoch, tasks.data(), scores.data(), n));
    }

    std::vector<double> f(RMRL_GTS_MAX_BINS_PER_AXIS), f_bar(RMRL_GTS_MAX_BINS_PER_AXIS);
    size_t bins = 0;
    check(rmrl_gts_f(engine.get(), f.data(), f.size(), &bins));
    check(rmrl_gts_f_bar(engine.get(), f_bar.data(), f_bar.size(), &bins));
    expect(bins == 60, "sixty bins on [-3, 3]");
    double lo = 2.0, hi = -1.0;
    for (size_t b = 0; b < bins; ++b) {
        lo = std::fmin(lo, f_bar[b]);
        hi = std::fmax(hi, f_bar[b]);
    }
    expect(lo == 0.0 && hi == 1.0, "f_bar is min-max normalised");

    bool threw = false;
    try {
        size_t n = 0;
        check(rmrl_gts_next_tasks(engine.get(), 99, tasks.data(), tasks.size(), &n));
    } catch (const std::runtime_error& e) {
        threw = std::string(e.what()) == "epoch is not the one the engine expects next";
    }
    expect(threw, "a wrong epoch is reported with its message");

    std::printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}
