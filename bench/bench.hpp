#pragma once
// Shared helpers of dfcouple's benchmarks (bench/*.cpp). docs/bench.md states the
// conventions they serve:
//   - stdout carries one JSON object per line (JsonLine, record(), ratio_record());
//   - human text goes to stderr (note());
//   - loop_s is the stepping loop alone, timed on steady_clock (Timer, repeat());
//   - threads is OMP_NUM_THREADS (env_threads(), 1 when unset);
//   - `--quick` on the command line asks for the quick set (parse_quick(), quick()):
//     fewer or smaller cases, every result line marked "quick": true.
// No JSON library: the builder below writes flat objects of strings, numbers,
// booleans and null, which is all a result line holds.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>

namespace dfcouple::bench {

// ------------------------------------------------------------------ JSON lines

/// `s` as a JSON string literal, quotes included: escapes '"', '\\' and every
/// control character below 0x20 (\b \f \n \r \t by name, the rest as \u00XX).
/// Other bytes pass through unchanged, so UTF-8 text stays UTF-8.
[[nodiscard]] inline std::string json_string(std::string_view s) {
    std::string out;
    out.reserve(s.size() + 2);
    out.push_back('"');
    for (const char ch : s) {
        const auto c = static_cast<unsigned char>(ch);
        switch (c) {
            case '"': out += "\\\""; break;
            case '\\': out += "\\\\"; break;
            case '\b': out += "\\b"; break;
            case '\f': out += "\\f"; break;
            case '\n': out += "\\n"; break;
            case '\r': out += "\\r"; break;
            case '\t': out += "\\t"; break;
            default:
                if (c < 0x20) {
                    out += fmt::format("\\u{:04x}", static_cast<unsigned>(c));
                } else {
                    out.push_back(ch);
                }
        }
    }
    out.push_back('"');
    return out;
}

/// A double as a JSON number: the shortest text that reads back to the same
/// double (fmt's "{}", Dragonbox), so no digit is lost; NaN and +-inf (which
/// JSON cannot hold) become null.
[[nodiscard]] inline std::string json_number(double x) {
    if (!std::isfinite(x)) return "null";
    return fmt::format("{}", x);
}

/// One flat JSON object, built key by key and written as one line. Keys keep
/// the order of their first add(); adding a key again replaces its value.
///
///   JsonLine().add("bench", "coupler").add("n", 1).add("error", 1e-4).print();
class JsonLine {
public:
    JsonLine& add(std::string_view key, double v) { return put(key, json_number(v)); }
    JsonLine& add(std::string_view key, std::optional<double> v) {
        return put(key, v ? json_number(*v) : std::string("null"));
    }
    template <std::integral T>
        requires(!std::same_as<T, bool>)
    JsonLine& add(std::string_view key, T v) {
        return put(key, fmt::format("{}", v));
    }
    JsonLine& add(std::string_view key, bool v) { return put(key, v ? "true" : "false"); }
    JsonLine& add(std::string_view key, std::string_view v) { return put(key, json_string(v)); }
    JsonLine& add(std::string_view key, const std::string& v) { return put(key, json_string(v)); }
    JsonLine& add(std::string_view key, const char* v) {
        return put(key, v ? json_string(v) : std::string("null"));
    }
    JsonLine& add(std::string_view key, std::nullptr_t) { return put(key, "null"); }
    JsonLine& add_null(std::string_view key) { return put(key, "null"); }

    [[nodiscard]] bool has(std::string_view key) const { return find(key) != fields_.end(); }
    [[nodiscard]] bool empty() const noexcept { return fields_.empty(); }

    /// The object on one line, no trailing newline.
    [[nodiscard]] std::string str() const {
        std::string out = "{";
        for (std::size_t i = 0; i < fields_.size(); ++i) {
            if (i) out += ',';
            out += json_string(fields_[i].first);
            out += ':';
            out += fields_[i].second;
        }
        out += '}';
        return out;
    }

    /// Writes the line and a newline to `f` (stdout by default) and flushes, so
    /// a run that dies later keeps the lines already written.
    void print(std::FILE* f = stdout) const {
        fmt::print(f, "{}\n", str());
        std::fflush(f);
    }

private:
    using Field = std::pair<std::string, std::string>;  // key, JSON text of the value

    [[nodiscard]] std::vector<Field>::const_iterator find(std::string_view key) const {
        return std::find_if(fields_.begin(), fields_.end(), [&](const Field& p) { return p.first == key; });
    }
    JsonLine& put(std::string_view key, std::string json) {
        auto it = std::find_if(fields_.begin(), fields_.end(), [&](const Field& p) { return p.first == key; });
        if (it != fields_.end()) {
            it->second = std::move(json);
        } else {
            fields_.emplace_back(std::string(key), std::move(json));
        }
        return *this;
    }

    std::vector<Field> fields_;
};

// ------------------------------------------------------------------ quick runs

/// Whether this run is the quick set (`--quick`, see parse_quick()). One flag per
/// process: a bench is either quick or full from its first line to its last.
inline bool& quick_flag() noexcept {
    static bool q = false;
    return q;
}
[[nodiscard]] inline bool quick() noexcept { return quick_flag(); }

/// Takes every "--quick" out of argv (argc shrinks, argv[argc] stays null) and sets
/// quick() when there was one, so that a bench parses the rest of its arguments as
/// before. Returns quick().
inline bool parse_quick(int& argc, char** argv) {
    int out = 1;
    for (int a = 1; a < argc; ++a) {
        if (std::string_view(argv[a]) == "--quick") {
            quick_flag() = true;
        } else {
            argv[out++] = argv[a];
        }
    }
    argc = out;
    argv[argc] = nullptr;
    return quick();
}

/// parse_quick() for a bench that takes no other argument: anything else left in
/// argv is refused (its name on stderr, exit status 2).
inline bool parse_quick_only(int& argc, char** argv, const char* program) {
    const bool q = parse_quick(argc, argv);
    if (argc > 1) {
        std::fprintf(stderr, "%s: unknown argument '%s' (usage: %s [--quick])\n", program, argv[1], program);
        std::exit(2);
    }
    return q;
}

// ------------------------------------------------------------------ result lines

inline constexpr double no_error = std::numeric_limits<double>::quiet_NaN();

/// The fields every result line carries (docs/bench.md). Fill it with designated
/// initializers, leaving out what keeps its default; record() turns it into a
/// JsonLine to which a benchmark adds its own fields. (Every member has a default
/// member initializer: that keeps g++/clang++ -Wextra from flagging the members a
/// designated initializer leaves out.)
struct Record {
    std::string bench{};            ///< benchmark name: the stem of bench/<bench>.cpp
    std::string code = "dfcouple";  ///< "dfcouple" or the peer's name ("lammps", "yardstick", ...)
    std::string case_name{};        ///< scene/variant, "<family>_<swept value>", e.g. "low_mode_n4_f0.2"
    std::string family{};           ///< optional: the series the case belongs to (default: case minus its last "_" token)
    std::int64_t n = 1;           ///< problem size: particles, zones, DOFs, ...
    std::int64_t steps = 0;       ///< steps of the timed loop
    int threads = 1;              ///< OMP_NUM_THREADS of the run (env_threads())
    double loop_s = 0;            ///< the stepping loop alone (s, steady_clock)
    double wall_s = 0;            ///< the whole run of the case, setup included (s)
    double error = no_error;      ///< relative error against a reference; NaN -> null (none)

    /// n * steps / loop_s: item-steps per second (NaN when loop_s is not > 0).
    [[nodiscard]] double rate() const {
        return loop_s > 0 ? static_cast<double>(n) * static_cast<double>(steps) / loop_s
                          : std::numeric_limits<double>::quiet_NaN();
    }
};

/// The compiler that built the bench ("clang++ 14.0.6", "g++ 12.2.0"): the speed of a
/// header-only library is its user's compiler's, so every line says which it was.
[[nodiscard]] inline std::string compiler() {
#if defined(__clang__)
    return fmt::format("clang++ {}.{}.{}", __clang_major__, __clang_minor__, __clang_patchlevel__);
#elif defined(__GNUC__)
    return fmt::format("g++ {}.{}.{}", __GNUC__, __GNUC_MINOR__, __GNUC_PATCHLEVEL__);
#else
    return "unknown";
#endif
}

/// The standard fields of `r`, in the documented order; add extras to the result.
[[nodiscard]] inline JsonLine record(const Record& r) {
    JsonLine j;
    j.add("bench", r.bench).add("code", r.code).add("case", r.case_name);
    if (!r.family.empty()) j.add("family", r.family);
    j.add("n", r.n)
        .add("steps", r.steps)
        .add("threads", r.threads)
        .add("loop_s", r.loop_s)
        .add("wall_s", r.wall_s)
        .add("rate", r.rate())
        .add("error", r.error)
        .add("compiler", compiler());
    if (quick()) j.add("quick", true);  // full runs keep their lines as they were
    return j;
}

/// The "ratio" line of a case that ran both dfcouple (`ours`) and a peer in the
/// same invocation: rate = ours.rate() / peer.rate() (dimensionless, > 1 means
/// dfcouple is faster); loop_s, wall_s and error are null; the two measured
/// rates and the peer's name come along as extra fields.
[[nodiscard]] inline JsonLine ratio_record(const Record& ours, const Record& peer) {
    const double ro = ours.rate(), rp = peer.rate();
    JsonLine j;
    j.add("bench", ours.bench).add("code", "ratio").add("case", ours.case_name);
    if (!ours.family.empty()) j.add("family", ours.family);
    j.add("n", ours.n)
        .add("steps", ours.steps)
        .add("threads", ours.threads)
        .add_null("loop_s")
        .add_null("wall_s")
        .add("rate", rp > 0 ? ro / rp : std::numeric_limits<double>::quiet_NaN())
        .add_null("error")
        .add("peer", peer.code)
        .add("ours_rate", ro)
        .add("peer_rate", rp)
        .add("compiler", compiler());
    if (quick()) j.add("quick", true);
    return j;
}

// ------------------------------------------------------------------ time, threads, text

/// Seconds on std::chrono::steady_clock since construction or the last restart().
class Timer {
public:
    using clock = std::chrono::steady_clock;
    Timer() noexcept : t0_(clock::now()) {}
    void restart() noexcept { t0_ = clock::now(); }
    [[nodiscard]] double seconds() const noexcept {
        return std::chrono::duration<double>(clock::now() - t0_).count();
    }

private:
    clock::time_point t0_;
};

/// What one run of a case took.
struct Timing {
    double loop_s = 0;  ///< the stepping loop alone
    double wall_s = 0;  ///< the whole run, setup included
};

/// How often repeat() runs a case: at least min_runs times, then until the loops
/// add up to min_total_s, never more than max_runs times.
struct RepeatPolicy {
    int min_runs = 3;
    int max_runs = 1000;
    double min_total_s = 0.2;
};

/// The runs of a case: the fastest loop (what loop_s reports), the median loop,
/// the wall time of the fastest run, and the number of runs.
struct Repeated {
    Timing best;
    double median_loop_s = 0;
    int runs = 0;
};

/// Runs `run` (a callable returning Timing, a full fresh run of the case each
/// time) as `policy` says and keeps the fastest loop: the least disturbed by
/// the rest of the machine.
template <class Run>
[[nodiscard]] Repeated repeat(Run&& run, RepeatPolicy policy = {}) {
    std::vector<Timing> t;
    double total = 0;
    while (static_cast<int>(t.size()) < std::max(1, policy.min_runs) ||
           (total < policy.min_total_s && static_cast<int>(t.size()) < policy.max_runs)) {
        t.push_back(run());
        total += t.back().loop_s;
    }
    Repeated r;
    r.runs = static_cast<int>(t.size());
    r.best = *std::min_element(t.begin(), t.end(), [](const Timing& a, const Timing& b) { return a.loop_s < b.loop_s; });
    std::vector<double> loops;
    for (const Timing& x : t) loops.push_back(x.loop_s);
    std::sort(loops.begin(), loops.end());
    const std::size_t k = loops.size() / 2;
    r.median_loop_s = loops.size() % 2 ? loops[k] : 0.5 * (loops[k - 1] + loops[k]);
    return r;
}

/// Keeps the compiler from dropping a computation whose result is unused.
template <class T>
inline void do_not_optimize(const T& value) {
#if defined(__GNUC__) || defined(__clang__)
    __asm__ __volatile__("" : : "g"(&value) : "memory");
#else
    const volatile void* volatile sink = &value;
    (void)sink;
#endif
}

/// The thread count of the run: the first entry of OMP_NUM_THREADS (which may be
/// a nested list such as "4,2"), 1 when it is unset, empty or not a positive number.
[[nodiscard]] inline int env_threads() {
    const char* s = std::getenv("OMP_NUM_THREADS");
    if (!s || !*s) return 1;
    char* end = nullptr;
    const long v = std::strtol(s, &end, 10);
    if (end == s || v <= 0 || v > std::numeric_limits<int>::max()) return 1;
    return static_cast<int>(v);
}

/// The 1-minute load average of the machine (/proc/loadavg), NaN where there is
/// none: a result line can carry it, since a loaded machine slows every rate.
[[nodiscard]] inline double load_average() {
    double v = std::numeric_limits<double>::quiet_NaN();
    if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
        if (std::fscanf(f, "%lf", &v) != 1) v = std::numeric_limits<double>::quiet_NaN();
        std::fclose(f);
    }
    return v;
}

/// Human text, to stderr (stdout is reserved for the JSON lines).
template <class... Args>
inline void note(fmt::format_string<Args...> f, Args&&... args) {
    fmt::print(stderr, f, std::forward<Args>(args)...);
}

// ------------------------------------------------------------------ coupled overhead

/// Processor time of the whole process (all its threads), s: unlike wall-clock time
/// it leaves out the time the process waits for a core on a shared machine.
[[nodiscard]] inline double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

/// The median of v (NaN for an empty v).
[[nodiscard]] inline double median(std::vector<double> v) {
    if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::sort(v.begin(), v.end());
    const std::size_t k = v.size() / 2;
    return v.size() % 2 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}

/// Per-step times (s/step, wall clock and processor) of a coupled run and of its two
/// domains stepped alone, one entry per round (interleave()).
struct InterleavedTimes {
    std::vector<double> coupled, discrete, continuum;              ///< wall clock
    std::vector<double> coupled_cpu, discrete_cpu, continuum_cpu;  ///< processor time
    double coupled_total_s = 0;                                    ///< every coupled timed step (wall clock)

    /// median coupled / (median discrete + median continuum): 1 when coupling costs nothing.
    [[nodiscard]] double overhead_ratio() const { return median(coupled) / (median(discrete) + median(continuum)); }
    [[nodiscard]] double overhead_ratio_cpu() const {
        return median(coupled_cpu) / (median(discrete_cpu) + median(continuum_cpu));
    }
};

/// The overhead fields of a result line from t: the three medians per step (wall clock
/// and processor) and both ratios (docs/bench-coupled.md, "The coupled block bench").
inline JsonLine& add_overhead(JsonLine& j, const InterleavedTimes& t) {
    j.add("coupled_step_s", median(t.coupled))
        .add("dem_alone_step_s", median(t.discrete))
        .add("fdm_alone_step_s", median(t.continuum))
        .add("overhead_ratio", t.overhead_ratio())
        .add("coupled_cpu_step_s", median(t.coupled_cpu))
        .add("dem_alone_cpu_step_s", median(t.discrete_cpu))
        .add("fdm_alone_cpu_step_s", median(t.continuum_cpu))
        .add("overhead_ratio_cpu", t.overhead_ratio_cpu());
    return j;
}

/// The coupled step against the two domains alone, timed in `rounds` interleaved rounds
/// (the machine's speed drifts, so every round has all three; take the medians). Each
/// callable runs `steps` steps when called with `steps`: `coupled` on the live scene,
/// `discrete` and `continuum` on copies of its domains made inside the call (the scene
/// itself is only ever stepped coupled).
template <class Coupled, class Discrete, class Continuum>
[[nodiscard]] InterleavedTimes interleave(int rounds, std::int64_t steps, Coupled&& coupled, Discrete&& discrete,
                                          Continuum&& continuum) {
    InterleavedTimes t;
    const auto per_step = [&](double s) { return s / static_cast<double>(steps); };
    const auto time = [&](auto&& run, std::vector<double>& wall, std::vector<double>& cpu) {
        const Timer w;
        const double c0 = cpu_seconds();
        run(steps);
        const double s = w.seconds();
        cpu.push_back(per_step(cpu_seconds() - c0));
        wall.push_back(per_step(s));
        return s;
    };
    for (int r = 0; r < rounds; ++r) {
        t.coupled_total_s += time(coupled, t.coupled, t.coupled_cpu);
        (void)time(discrete, t.discrete, t.discrete_cpu);
        (void)time(continuum, t.continuum, t.continuum_cpu);
    }
    return t;
}

}  // namespace dfcouple::bench
