// Named metric families with labels, and their rendering as Prometheus' text
// exposition format 0.0.4 (text_format.h).
//
// A family is one metric name with fixed label names; each set of label
// values is its own time series (a child), made on first use and kept for the
// process' life, so a reference to a child stays valid and a caller with
// fixed labels may keep it. Finding a child takes a shared lock on the family
// (a writer only when a new label set appears); updating it takes none
// (metric.h). State that lives elsewhere (streams, the gallery's size) is
// read at scrape time through a callback instead of being mirrored.
#pragma once

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <map>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pmf/metrics/metric.h"

namespace pmf::metrics {

enum class MetricType { kCounter, kGauge, kHistogram };

// Label values in the order of the family's label names.
using LabelValues = std::vector<std::string>;

// Orders label value lists of any string type alike, so a family finds a
// child by string_views without building the key's strings.
struct LabelValuesLess {
  using is_transparent = void;
  template <class A, class B>
  bool operator()(const A& a, const B& b) const {
    return std::lexicographical_compare(
        a.begin(), a.end(), b.begin(), b.end(),
        [](std::string_view x, std::string_view y) { return x < y; });
  }
};

template <class Metric>
class Family {
 public:
  Family(std::vector<std::string> label_names, std::function<std::unique_ptr<Metric>()> make)
      : label_names_(std::move(label_names)), make_(std::move(make)) {}

  // The child of these label values (as many as the family has label names).
  Metric& With(std::span<const std::string_view> values) {
    assert(values.size() == label_names_.size());
    {
      const std::shared_lock lock(mutex_);
      if (const auto found = children_.find(values); found != children_.end()) {
        return *found->second;
      }
    }
    const std::unique_lock lock(mutex_);
    auto [child, inserted] = children_.try_emplace(LabelValues(values.begin(), values.end()));
    if (inserted) child->second = make_();
    return *child->second;
  }
  Metric& With(std::initializer_list<std::string_view> values) {
    return With(std::span<const std::string_view>(values.begin(), values.size()));
  }

  const std::vector<std::string>& label_names() const { return label_names_; }
  // Calls `fn(values, metric)` for every child, in label order.
  template <class Fn>
  void ForEach(Fn&& fn) const {
    const std::shared_lock lock(mutex_);
    for (const auto& [values, metric] : children_) fn(values, *metric);
  }

 private:
  const std::vector<std::string> label_names_;
  const std::function<std::unique_ptr<Metric>()> make_;
  mutable std::shared_mutex mutex_;
  std::map<LabelValues, std::unique_ptr<Metric>, LabelValuesLess> children_;
};

// One sample a callback reports.
struct Sample {
  LabelValues labels;
  double value = 0;
};

class Registry;

// Keeps a callback registered; unregisters it when destroyed, after any
// scrape that is running it has finished.
class CallbackRegistration {
 public:
  CallbackRegistration() = default;
  CallbackRegistration(Registry* registry, std::uint64_t id) : registry_(registry), id_(id) {}
  CallbackRegistration(CallbackRegistration&& other) noexcept;
  CallbackRegistration& operator=(CallbackRegistration&& other) noexcept;
  ~CallbackRegistration();

 private:
  Registry* registry_ = nullptr;
  std::uint64_t id_ = 0;
};

class Registry {
 public:
  Registry();
  ~Registry();  // after every CallbackRegistration of it
  Registry(const Registry&) = delete;
  Registry& operator=(const Registry&) = delete;

  // Names and label names must be valid Prometheus names (text_format.h)
  // and a family name is registered once, else the process aborts (a bug in
  // the caller's constants). Counters' names end in _total.
  Family<Counter>& AddCounter(std::string name, std::string help,
                              std::vector<std::string> label_names = {});
  Family<Gauge>& AddGauge(std::string name, std::string help,
                          std::vector<std::string> label_names = {});
  // `upper_bounds` as Histogram's; "le" is added as the last label.
  Family<Histogram>& AddHistogram(std::string name, std::string help,
                                  std::vector<std::string> label_names,
                                  std::vector<double> upper_bounds);

  // A counter or gauge family whose samples `collect` gives at each scrape.
  // One name may be registered by several owners (two servers in one
  // process): it renders as one family, samples with the same labels added
  // up. `collect` runs on the scraping thread and must be quick.
  using Collect = std::function<std::vector<Sample>()>;
  [[nodiscard]] CallbackRegistration AddCallback(std::string name, std::string help,
                                                 MetricType type,
                                                 std::vector<std::string> label_names,
                                                 Collect collect);

  // Every family, sorted by name, in text format 0.0.4: # HELP, # TYPE and
  // the samples; histograms as cumulative _bucket{le=...} up to +Inf, _sum
  // and _count. A family without samples yet gives its HELP and TYPE only.
  std::string Render() const;

 private:
  friend class CallbackRegistration;
  struct Static;
  struct Callback {
    std::string help;
    MetricType type;
    std::vector<std::string> label_names;
    Collect collect;
  };
  // The three Add* above: a family whose children `make` makes.
  template <class Metric>
  Family<Metric>& AddStatic(std::string name, std::string help, MetricType type,
                            std::vector<std::string> label_names,
                            std::function<std::unique_ptr<Metric>()> make);
  // Aborts on an invalid name or label name, or a name already taken.
  void CheckNewName(const std::string& name, const std::vector<std::string>& label_names,
                    bool callback) const;
  void Unregister(std::uint64_t id);

  mutable std::mutex mutex_;  // guards the maps (not the families' children)
  std::map<std::string, std::unique_ptr<Static>> families_;
  // By name, then registration id.
  std::map<std::string, std::map<std::uint64_t, Callback>> callbacks_;
  std::map<std::uint64_t, std::string> callback_names_;
  std::uint64_t next_id_ = 1;
};

}  // namespace pmf::metrics
