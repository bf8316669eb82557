#pragma once
// A console reporter that also prints, once all benchmarks have run, ns per item and the ratio
// of every variant to a reference variant measured in the same run. Benchmarks are named
// "<variant>/<case>" and report counter "items" (work items per iteration: track-instances,
// joint-instances); with --benchmark_repetitions the medians are compared, else the single run.
// Benchmarks marked UseRealTime() are compared by wall time (multi-threaded ones must be: CPU
// time counts the calling thread only), the others by CPU time, steadier on a loaded machine.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace anim_bench {

class ratio_reporter : public benchmark::ConsoleReporter {
public:
    explicit ratio_reporter(std::string reference) : reference_(std::move(reference)) {}

    void ReportRuns(const std::vector<Run>& runs) override {
        ConsoleReporter::ReportRuns(runs);
        for (const Run& run : runs) {
            if (run.error_occurred) continue;
            const bool median = run.run_type == Run::RT_Aggregate && run.aggregate_name == "median";
            if (run.run_type == Run::RT_Aggregate && !median) continue;
            const std::string name = run.run_name.str();
            const auto slash = name.find('/');
            if (slash == std::string::npos) continue;
            entry& e = results_[name.substr(slash + 1)][name.substr(0, slash)];
            // A median replaces the single repetitions; otherwise the first single run counts.
            if (!median && e.set) continue;
            const auto items = run.counters.find("items");
            const bool wall = run.run_name.time_type == "real_time";
            e.ns_per_frame = (wall ? run.GetAdjustedRealTime() : run.GetAdjustedCPUTime()) * to_ns(run.time_unit);
            e.wall = wall;
            e.items = items == run.counters.end() ? 1.0 : items->second.value;
            e.set = true;
            e.median = median;
        }
    }

    void Finalize() override {
        ConsoleReporter::Finalize();
        std::printf("\nSummary (%s; ratio = variant / %s, > 1 means slower than %s):\n",
                    any_median() ? "medians" : "single runs", reference_.c_str(), reference_.c_str());
        std::printf("%-30s %-16s %5s %12s %12s %8s\n", "case", "variant", "time", "ms/frame", "ns/item", "ratio");
        for (const auto& [case_name, variants] : results_) {
            const auto ref = variants.find(reference_);
            for (const auto& [variant, e] : variants) {
                const double ns_item = e.ns_per_frame / e.items;
                const char* clock = e.wall ? "wall" : "cpu";
                if (ref != variants.end())
                    std::printf("%-30s %-16s %5s %12.4f %12.2f %8.2f\n", case_name.c_str(), variant.c_str(), clock,
                                e.ns_per_frame * 1e-6, ns_item,
                                ns_item / (ref->second.ns_per_frame / ref->second.items));
                else
                    std::printf("%-30s %-16s %5s %12.4f %12.2f %8s\n", case_name.c_str(), variant.c_str(), clock,
                                e.ns_per_frame * 1e-6, ns_item, "-");
            }
        }
        std::fflush(stdout);
    }

private:
    struct entry {
        double ns_per_frame = 0.0;
        double items = 1.0;
        bool set = false;
        bool median = false;
        bool wall = false;
    };

    static double to_ns(benchmark::TimeUnit unit) {
        switch (unit) {
        case benchmark::kNanosecond: return 1.0;
        case benchmark::kMicrosecond: return 1e3;
        case benchmark::kMillisecond: return 1e6;
        case benchmark::kSecond: return 1e9;
        }
        return 1.0;
    }

    bool any_median() const {
        for (const auto& c : results_)
            for (const auto& v : c.second)
                if (v.second.median) return true;
        return false;
    }

    std::string reference_;
    std::map<std::string, std::map<std::string, entry>> results_;
};

/// main() body for a benchmark executable using ratio_reporter.
inline int run_with_ratios(int argc, char** argv, const char* reference) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    ratio_reporter reporter(reference);
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    return 0;
}

}  // namespace anim_bench
