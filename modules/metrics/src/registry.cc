#include "pmf/metrics/registry.h"

#include <cstdio>
#include <cstdlib>
#include <utility>
#include <variant>

#include "pmf/metrics/text_format.h"

namespace pmf::metrics {
namespace {

const char* TypeName(MetricType type) {
  switch (type) {
    case MetricType::kCounter:
      return "counter";
    case MetricType::kGauge:
      return "gauge";
    case MetricType::kHistogram:
      return "histogram";
  }
  return "untyped";
}

void AppendHeader(const std::string& name, const std::string& help, MetricType type,
                  std::string* out) {
  out->append("# HELP ").append(name).append(" ").append(EscapeHelp(help)).append("\n");
  out->append("# TYPE ").append(name).append(" ").append(TypeName(type)).append("\n");
}

// name{a="x",b="y"} value, with `extra` (le="...") as the last label.
void AppendSample(std::string_view name, const std::vector<std::string>& label_names,
                  const LabelValues& values, const std::pair<std::string, std::string>* extra,
                  double value, std::string* out) {
  out->append(name);
  if (!label_names.empty() || extra != nullptr) {
    out->append("{");
    for (std::size_t i = 0; i < label_names.size(); ++i) {
      if (i > 0) out->append(",");
      out->append(label_names[i]).append("=\"").append(EscapeLabelValue(values[i])).append("\"");
    }
    if (extra != nullptr) {
      if (!label_names.empty()) out->append(",");
      out->append(extra->first).append("=\"").append(extra->second).append("\"");
    }
    out->append("}");
  }
  out->append(" ").append(FormatValue(value)).append("\n");
}

void AppendHistogram(const std::string& name, const std::vector<std::string>& label_names,
                     const LabelValues& values, const Histogram& histogram, std::string* out) {
  const Histogram::Snapshot snapshot = histogram.Read();
  const std::vector<double>& bounds = histogram.upper_bounds();
  std::uint64_t cumulative = 0;
  std::pair<std::string, std::string> le{"le", ""};
  for (std::size_t i = 0; i <= bounds.size(); ++i) {
    cumulative += snapshot.bucket_counts[i];
    le.second = i < bounds.size() ? FormatValue(bounds[i]) : "+Inf";
    AppendSample(name + "_bucket", label_names, values, &le, static_cast<double>(cumulative), out);
  }
  AppendSample(name + "_sum", label_names, values, nullptr, snapshot.sum, out);
  // The +Inf bucket's total, read once: _count always equals it.
  AppendSample(name + "_count", label_names, values, nullptr, static_cast<double>(cumulative), out);
}

}  // namespace

struct Registry::Static {
  std::string help;
  MetricType type;
  std::variant<std::unique_ptr<Family<Counter>>, std::unique_ptr<Family<Gauge>>,
               std::unique_ptr<Family<Histogram>>>
      family;

  void Append(const std::string& name, std::string* out) const {
    AppendHeader(name, help, type, out);
    if (const auto* counters = std::get_if<std::unique_ptr<Family<Counter>>>(&family)) {
      const auto& names = (*counters)->label_names();
      (*counters)->ForEach([&](const LabelValues& values, const Counter& counter) {
        AppendSample(name, names, values, nullptr, static_cast<double>(counter.value()), out);
      });
    } else if (const auto* gauges = std::get_if<std::unique_ptr<Family<Gauge>>>(&family)) {
      const auto& names = (*gauges)->label_names();
      (*gauges)->ForEach([&](const LabelValues& values, const Gauge& gauge) {
        AppendSample(name, names, values, nullptr, gauge.value(), out);
      });
    } else {
      const auto& histograms = std::get<std::unique_ptr<Family<Histogram>>>(family);
      const auto& names = histograms->label_names();
      histograms->ForEach([&](const LabelValues& values, const Histogram& histogram) {
        AppendHistogram(name, names, values, histogram, out);
      });
    }
  }
};

CallbackRegistration::CallbackRegistration(CallbackRegistration&& other) noexcept
    : registry_(std::exchange(other.registry_, nullptr)), id_(other.id_) {}

CallbackRegistration& CallbackRegistration::operator=(CallbackRegistration&& other) noexcept {
  if (this != &other) {
    if (registry_ != nullptr) registry_->Unregister(id_);
    registry_ = std::exchange(other.registry_, nullptr);
    id_ = other.id_;
  }
  return *this;
}

CallbackRegistration::~CallbackRegistration() {
  if (registry_ != nullptr) registry_->Unregister(id_);
}

Registry::Registry() = default;
Registry::~Registry() = default;

void Registry::CheckNewName(const std::string& name, const std::vector<std::string>& label_names,
                            bool callback) const {
  // Names are the program's constants: a bad one is a bug to stop at once,
  // not a state to serve (Prometheus would reject the whole scrape).
  // Callbacks of several owners may share a name (AddCallback).
  bool valid = IsValidMetricName(name) && !families_.contains(name) &&
               (callback || !callbacks_.contains(name));
  for (const std::string& label : label_names) valid = valid && IsValidLabelName(label);
  if (!valid) {
    std::fprintf(stderr, "pmf::metrics: metric %s has an invalid name or label, or is taken\n",
                 name.c_str());
    std::abort();
  }
}

template <class Metric>
Family<Metric>& Registry::AddStatic(std::string name, std::string help, MetricType type,
                                    std::vector<std::string> label_names,
                                    std::function<std::unique_ptr<Metric>()> make) {
  const std::lock_guard lock(mutex_);
  CheckNewName(name, label_names, /*callback=*/false);
  const bool unlabelled = label_names.empty();
  auto family = std::make_unique<Family<Metric>>(std::move(label_names), std::move(make));
  Family<Metric>& made = *family;
  // A family without labels has its one series from the start (it shows 0).
  if (unlabelled) made.With({});
  families_[std::move(name)] =
      std::make_unique<Static>(Static{std::move(help), type, std::move(family)});
  return made;
}

Family<Counter>& Registry::AddCounter(std::string name, std::string help,
                                      std::vector<std::string> label_names) {
  return AddStatic<Counter>(std::move(name), std::move(help), MetricType::kCounter,
                            std::move(label_names), [] { return std::make_unique<Counter>(); });
}

Family<Gauge>& Registry::AddGauge(std::string name, std::string help,
                                  std::vector<std::string> label_names) {
  return AddStatic<Gauge>(std::move(name), std::move(help), MetricType::kGauge,
                          std::move(label_names), [] { return std::make_unique<Gauge>(); });
}

Family<Histogram>& Registry::AddHistogram(std::string name, std::string help,
                                          std::vector<std::string> label_names,
                                          std::vector<double> upper_bounds) {
  return AddStatic<Histogram>(
      std::move(name), std::move(help), MetricType::kHistogram, std::move(label_names),
      [bounds = std::move(upper_bounds)] { return std::make_unique<Histogram>(bounds); });
}

CallbackRegistration Registry::AddCallback(std::string name, std::string help, MetricType type,
                                           std::vector<std::string> label_names, Collect collect) {
  const std::lock_guard lock(mutex_);
  // Histograms are not read through callbacks.
  CheckNewName(type == MetricType::kHistogram ? "" : name, label_names, /*callback=*/true);
  const std::uint64_t id = next_id_++;
  callbacks_[name].emplace(
      id, Callback{std::move(help), type, std::move(label_names), std::move(collect)});
  callback_names_.emplace(id, std::move(name));
  return CallbackRegistration(this, id);
}

void Registry::Unregister(std::uint64_t id) {
  const std::lock_guard lock(mutex_);
  const auto named = callback_names_.find(id);
  if (named == callback_names_.end()) return;
  const auto family = callbacks_.find(named->second);
  family->second.erase(id);
  if (family->second.empty()) callbacks_.erase(family);
  callback_names_.erase(named);
}

std::string Registry::Render() const {
  const std::lock_guard lock(mutex_);
  // Both maps are sorted by name; merged, the output is too.
  std::map<std::string_view, std::function<void(std::string*)>> by_name;
  for (const auto& [name, family] : families_) {
    by_name.emplace(name, [&name, &family](std::string* out) { family->Append(name, out); });
  }
  for (const auto& [name, registrations] : callbacks_) {
    by_name.emplace(name, [&name, &registrations](std::string* out) {
      const Callback& first = registrations.begin()->second;
      std::map<LabelValues, double, LabelValuesLess> summed;
      for (const auto& [id, callback] : registrations) {
        for (Sample& sample : callback.collect()) summed[std::move(sample.labels)] += sample.value;
      }
      AppendHeader(name, first.help, first.type, out);
      for (const auto& [labels, value] : summed) {
        AppendSample(name, first.label_names, labels, nullptr, value, out);
      }
    });
  }
  std::string out;
  for (const auto& [name, append] : by_name) append(&out);
  return out;
}

}  // namespace pmf::metrics
