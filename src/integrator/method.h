#pragma once
// What a method declares about itself: its options (name, help, default, valid range or
// choices), its counters and its AOV channels. The command line builds its flags, its --help
// and its validation from these declarations, the statistics name the counters, and --aov
// offers the channels, so adding a method means adding its files and one registration line
// (docs/architecture.md, "Adding a method"), with no edit to a central options struct, counter
// struct, AOV list or the CLI.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace mdlc::integrator {

class Integrator;
struct PixelResult;

/// A value of a method option: a real, an integer or one of a set of words.
using OptionValue = std::variant<double, int64_t, std::string>;

/// One option a method declares. Real and integer options are finite and within [min, max];
/// choice options take one of `choices`.
struct OptionSpec {
    enum class Kind { Real, Integer, Choice };
    std::string name;  ///< the flag without its dashes ("threshold" is --threshold)
    std::string help;
    Kind kind = Kind::Real;
    OptionValue defaultValue = 0.0;
    double min = 0.0, max = 0.0;       ///< Real and Integer: inclusive range
    std::vector<std::string> choices;  ///< Choice: the accepted words
    bool powerOfTwo = false;           ///< Integer: only powers of two are accepted

    static OptionSpec real(std::string name, std::string help, double def, double min, double max);
    static OptionSpec integer(std::string name, std::string help, int64_t def, int64_t min,
                              int64_t max);
    static OptionSpec choice(std::string name, std::string help, std::string def,
                             std::vector<std::string> choices);

    /// The value as text for --help and messages ("0.02", "1000", "pixel").
    static std::string format(const OptionValue& v);
    /// "a real in [0, 1]", "an integer in [0, 2147483647]", "one of pixel, max, rss".
    std::string domain() const;
    /// Throws mdlc::Error naming the option, the value and the domain unless v is of the
    /// option's kind and within its domain.
    void check(const OptionValue& v) const;
    /// Parses and checks `text` as given to --name. Throws mdlc::Error that names the option,
    /// the value and the domain.
    OptionValue parse(const std::string& text) const;
};

/// Option values of one method, by option name. Values that are not set take the method's
/// declared default (resolve()).
class MethodOptions {
  public:
    MethodOptions() = default;
    MethodOptions(std::initializer_list<std::pair<const std::string, OptionValue>> values)
        : values_(values) {}
    void set(const std::string& name, OptionValue v) { values_[name] = std::move(v); }
    bool has(const std::string& name) const { return values_.count(name) > 0; }
    const std::map<std::string, OptionValue>& values() const { return values_; }

    /// Typed reads; throw mdlc::Error when the option is missing or of another kind.
    double real(const std::string& name) const;
    int64_t integer(const std::string& name) const;
    const std::string& word(const std::string& name) const;

  private:
    std::map<std::string, OptionValue> values_;
};

/// A counter a method keeps per pixel beyond the common ones (gather points, pairs evaluated,
/// shadow rays, cut size). Summed over the image and written into the statistics by name.
struct CounterSpec {
    std::string name;  ///< a JSON key, e.g. "anchor_pixels"
    std::string help;
};

/// An extra EXR channel (--aov NAME): a per-pixel value read from the pixel's result.
struct AovSpec {
    std::string name;  ///< the channel's name, e.g. "cutsize"
    std::string help;
    std::function<float(const PixelResult&)> value;
};

/// Per-image data a method reads besides the scene, camera, light points and gather options.
struct MethodNeeds {
    bool lightTrees = false;  ///< the light forests (light/light_sets.h), built as the build phase
};

/// One entry of the factory table: everything the program knows about a method.
struct MethodInfo {
    std::string name;
    std::string description;
    std::vector<OptionSpec> options;
    std::vector<CounterSpec> counters;  ///< at most PixelCounters::kMaxMethodCounters
    std::vector<AovSpec> aovs;          ///< beyond the common ones (commonAovs())
    MethodNeeds needs;
    /// Makes the method from its options, every declared option set (resolve()).
    std::function<std::unique_ptr<Integrator>(const MethodOptions&)> make;

    const OptionSpec* option(const std::string& name) const;
    /// The options with every declared option set: `given` where it sets one (checked against
    /// the declaration), the default otherwise. Throws mdlc::Error for an option the method
    /// does not declare or a value outside its domain.
    MethodOptions resolve(const MethodOptions& given) const;
    /// The AOVs this method can write: the common ones, then its own.
    std::vector<AovSpec> allAovs() const;
    /// Makes the method from resolve(given).
    std::unique_ptr<Integrator> create(const MethodOptions& given = {}) const;
};

/// The AOVs every method writes: cutsize, rays, pairs (from the common counters).
const std::vector<AovSpec>& commonAovs();

/// The factory table: methods by name, in registration order.
class MethodTable {
  public:
    /// Adds a method; throws mdlc::Error when the name is taken or it declares more counters
    /// than PixelCounters holds.
    void add(MethodInfo m);
    const MethodInfo* find(const std::string& name) const;
    /// find(), or mdlc::Error "--method NAME: unknown method (available: ...)".
    const MethodInfo& get(const std::string& name) const;
    const std::vector<MethodInfo>& all() const { return methods_; }
    std::string names() const;  ///< "brute, lightcuts, mdlc"

  private:
    std::vector<MethodInfo> methods_;
};

/// The core layer's methods (brute force, lightcuts): integrator/core_methods.cpp.
void registerCoreMethods(MethodTable& table);

}  // namespace mdlc::integrator
