// rmrl_gts.hpp, the C++17 wrapper: every member, the exception and the
// std::error_code overloads, that a refused call leaves the engine unchanged
// (its snapshot compares equal), moves, and a short run that agrees with the
// C API's bit for bit. Run under valgrind by tests/run-abi.sh (no leak).
#include "rmrl_gts.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace {

int passed = 0, failed = 0;

void expect(bool ok, const char* what) {
    if (ok) {
        ++passed;
    } else {
        ++failed;
        std::printf("FAILED: %s\n", what);
    }
}

// A score that prefers low v: what a trainer would report.
std::vector<double> scores_of(const std::vector<double>& tasks) {
    std::vector<double> s;
    for (double v : tasks) s.push_back(-10.0 * v + std::sin(7.0 * v));
    return s;
}

template <typename F>
RmrlGtsStatus thrown_status(F call) {
    try {
        call();
    } catch (const rmrl_gts::Error& e) {
        return e.status();
    }
    return RMRL_GTS_OK;
}

}  // namespace

int main() {
    expect(std::strcmp(rmrl_gts::version(), RMRL_GTS_VERSION_STRING) == 0, "version() is the header's");
    RmrlGtsConfig config = rmrl_gts::default_config();
    config.n_epoch = 12;
    rmrl_gts::Engine engine(config);
    expect(engine.valid(), "a valid config makes an engine");
    expect(engine.config().tasks_per_epoch == 40 && engine.config().n_epoch == 12, "config() returns the engine's");
    rmrl_gts::Shape shape = engine.shape();
    expect(shape.dim == 1 && shape.bins_x == 30 && shape.bins_y == 1, "shape() of the paper's 1D box: 30 bins");
    expect(engine.bin_difficulty().size() == 30, "bin_difficulty() has a value a bin");

    // A refused construction: the exception, and the error_code overload's empty Engine.
    RmrlGtsConfig bad = config;
    bad.delta = 2.0;
    expect(thrown_status([&] { rmrl_gts::Engine e(bad); }) == RMRL_GTS_ERR_INVALID_DELTA, "a bad config throws its status");
    std::error_code ec;
    rmrl_gts::Engine empty(bad, ec);
    expect(!empty.valid() && ec.value() == RMRL_GTS_ERR_INVALID_DELTA && &ec.category() == &rmrl_gts::status_category(),
           "the error_code constructor sets the code and makes no engine");
    expect(ec.message() == rmrl_gts_status_str(RMRL_GTS_ERR_INVALID_DELTA), "the code's message is the library's");
    try {
        rmrl_gts::Engine e(bad);
    } catch (const rmrl_gts::Error& e) {
        expect(std::string(e.what()) == std::string("rmrl_gts: ") + rmrl_gts_status_str(RMRL_GTS_ERR_INVALID_DELTA),
               "what() names the library and the message");
        expect(e.code() == rmrl_gts::make_error_code(RMRL_GTS_ERR_INVALID_DELTA), "code() carries the status");
    }

    // A run through the wrapper and the same run through the C API agree bit for bit.
    RmrlGtsEngine* raw = nullptr;
    expect(rmrl_gts_new(&config, &raw) == RMRL_GTS_OK, "the C engine of the same config");
    bool same = true;
    for (uint32_t epoch = 0; epoch < 6; ++epoch) {
        expect(engine.epoch() == epoch, "epoch() is the next epoch");
        std::vector<double> tasks = engine.next_tasks(epoch);
        double c_tasks[RMRL_GTS_MAX_TASKS];
        size_t n = 0;
        rmrl_gts_next_tasks(raw, epoch, c_tasks, RMRL_GTS_MAX_TASKS, &n);
        same = same && n == tasks.size() && std::memcmp(c_tasks, tasks.data(), n * sizeof(double)) == 0;
        std::vector<double> scores = scores_of(tasks);
        engine.record(epoch, tasks, scores);
        rmrl_gts_record(raw, epoch, c_tasks, scores.data(), n);
    }
    expect(same && engine.epoch() == 6, "the wrapper draws the C API's tasks");
    std::vector<uint8_t> snapshot = engine.save();
    size_t len = 0;
    rmrl_gts_snapshot_len(raw, &len);
    std::vector<uint8_t> c_snapshot(len);
    rmrl_gts_save(raw, c_snapshot.data(), c_snapshot.size(), &len);
    expect(snapshot == c_snapshot, "save() gives the C API's snapshot");
    rmrl_gts_free(raw);

    // Per-bin answers and regions.
    std::vector<double> f = engine.f(), f_bar = engine.f_bar(), p = engine.p(), p_easy = engine.p(RMRL_GTS_REGION_EASY);
    double total = 0.0;
    for (double x : p) total += x;
    expect(f.size() == 30 && f_bar.size() == 30 && p.size() == 30 && p_easy.size() == 30, "per-bin answers have 30 values");
    expect(std::fabs(total - 1.0) < 1e-12, "p sums to 1");
    RmrlGtsRegions regions = engine.regions();
    expect(regions.m1 <= regions.m2, "regions() are ordered");

    // Refused calls change nothing: the snapshot is the same after each.
    expect(thrown_status([&] { engine.next_tasks(3); }) == RMRL_GTS_ERR_WRONG_EPOCH, "a wrong epoch throws");
    expect(engine.save() == snapshot, "a refused next_tasks leaves the engine as it was");
    std::vector<double> tasks = engine.next_tasks(6);
    std::vector<double> scores = scores_of(tasks);
    std::vector<double> short_scores(scores.begin(), scores.end() - 1);
    std::vector<uint8_t> drawn = engine.save();
    expect(thrown_status([&] { engine.record(6, tasks, short_scores); }) == RMRL_GTS_ERR_LENGTH_MISMATCH, "mismatched lengths throw");
    std::vector<double> nan_scores = scores;
    nan_scores[0] = std::nan("");
    engine.record(6, tasks, nan_scores, ec);
    expect(ec.value() == RMRL_GTS_ERR_NON_FINITE_SCORE, "the error_code record reports a NaN score");
    expect(engine.save() == drawn, "refused records leave the engine as it was");
    engine.record(6, tasks, scores, ec);
    expect(!ec && engine.epoch() == 7, "the error_code record succeeds and clears the code");
    double buffer[RMRL_GTS_MAX_TASKS];
    size_t count = engine.next_tasks(7, buffer, RMRL_GTS_MAX_TASKS);
    expect(count == 40, "next_tasks into a caller's buffer gives N tasks");
    engine.next_tasks(7, buffer, RMRL_GTS_MAX_TASKS, ec);
    expect(ec.value() == RMRL_GTS_ERR_OUT_OF_ORDER, "a second next_tasks is out of order");

    // Restore: a corrupted snapshot is refused and changes nothing; the saved one goes back.
    std::vector<uint8_t> before = engine.save();
    std::vector<uint8_t> corrupted = snapshot;
    corrupted[corrupted.size() / 2] ^= 0x40;
    expect(thrown_status([&] { engine.restore(corrupted); }) == RMRL_GTS_ERR_BAD_SNAPSHOT, "a corrupted snapshot throws");
    engine.restore(corrupted, ec);
    expect(ec.value() == RMRL_GTS_ERR_BAD_SNAPSHOT && engine.save() == before, "and leaves the engine as it was");
    engine.restore(snapshot);
    expect(engine.epoch() == 6 && engine.save() == snapshot, "restore() brings back the saved state");

    // Moves: the engine goes with the object, the moved-from one is empty, and freeing twice cannot happen.
    rmrl_gts::Engine moved(std::move(engine));
    expect(moved.valid() && !engine.valid() && moved.epoch() == 6, "a move constructor takes the engine");
    rmrl_gts::Engine other(config);
    other = std::move(moved);
    expect(other.valid() && !moved.valid() && other.save() == snapshot, "move assignment frees the old engine and takes the new");
    expect(thrown_status([&] { (void)engine.epoch(); }) == RMRL_GTS_ERR_NULL_POINTER, "a moved-from Engine refuses calls");

    // Caller memory, no allocation: the same draws as a heap engine.
    std::size_t size = rmrl_gts::Engine::size_for(config), align = rmrl_gts::Engine::alignment();
    expect(size > 0 && size <= rmrl_gts_engine_size() && align > 0, "size_for() and alignment()");
    std::vector<unsigned char> memory(size + align);
    void* at = memory.data();
    std::size_t room = memory.size();
    expect(std::align(align, size, at, room) != nullptr, "aligned memory");
    {
        rmrl_gts::Engine placed(at, room, config);
        rmrl_gts::Engine heap(config);
        for (uint32_t epoch = 0; epoch < 3; ++epoch) {
            std::vector<double> t = placed.next_tasks(epoch);
            expect(t == heap.next_tasks(epoch), "the engine in caller memory draws the heap engine's tasks");
            placed.record(epoch, t, scores_of(t));
            heap.record(epoch, t, scores_of(t));
        }
        expect(placed.save() == heap.save(), "and ends in the same state");
        expect(thrown_status([&] { rmrl_gts::Engine small(at, 16, config); }) != RMRL_GTS_OK, "too little memory is refused");
    }

    // A 3D box through the wrapper: its shape, three doubles a task, its config back.
    {
        RmrlGtsBoxConfig box = rmrl_gts::default_box_config();
        box.dim = 3;
        for (int k = 0; k < 3; ++k) {
            box.low[k] = 0.0;
            box.high[k] = 1.0;
            box.easy[k] = 0.25;
            box.scale[k] = 1.0;
            box.bin_width[k] = 0.25;
        }
        box.tasks_per_epoch = 8;
        box.interpolation = RMRL_GTS_INTERPOLATION_LINEAR;
        rmrl_gts::Engine cube(box);
        rmrl_gts::Shape s = cube.shape();
        expect(s.dim == 3 && s.bins_x == 4 && s.bins_y == 4 && s.bins_z == 4, "shape() of a 4 x 4 x 4 box");
        expect(cube.f().size() == 64 && cube.p().size() == 64, "per-bin queries cover all 64 bins");
        for (uint32_t epoch = 0; epoch < 4; ++epoch) {
            std::vector<double> t = cube.next_tasks(epoch);
            expect(t.size() == 8 * 3, "three doubles a task");
            cube.record(epoch, t, std::vector<double>(8, -1.0 * epoch));
        }
        expect(cube.box_config().interpolation == RMRL_GTS_INTERPOLATION_LINEAR, "box_config() returns the engine's");
        expect(cube.config().space_kind == RMRL_GTS_SPACE_BOX, "config() names it a box");
        box.scale[1] = 0.0;
        std::error_code ec;
        rmrl_gts::Engine refused(box, ec);
        expect(!refused.valid() && ec.value() == RMRL_GTS_ERR_INVALID_EASY_POINT, "a bad box sets its error_code");
        expect(rmrl_gts::Engine::size_for(rmrl_gts::default_box_config()) == rmrl_gts::Engine::size_for(rmrl_gts::default_config()),
               "the paper's velocity box needs what the paper's velocity config does");
    }

    std::printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}
