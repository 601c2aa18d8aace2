#include "integrator/method.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/error.h"
#include "integrator/integrator.h"

namespace mdlc::integrator {

OptionSpec OptionSpec::real(std::string name, std::string help, double def, double min,
                            double max) {
    OptionSpec s;
    s.name = std::move(name);
    s.help = std::move(help);
    s.kind = Kind::Real;
    s.defaultValue = def;
    s.min = min;
    s.max = max;
    return s;
}

OptionSpec OptionSpec::integer(std::string name, std::string help, int64_t def, int64_t min,
                               int64_t max) {
    OptionSpec s;
    s.name = std::move(name);
    s.help = std::move(help);
    s.kind = Kind::Integer;
    s.defaultValue = def;
    s.min = static_cast<double>(min);
    s.max = static_cast<double>(max);
    return s;
}

OptionSpec OptionSpec::choice(std::string name, std::string help, std::string def,
                              std::vector<std::string> choices) {
    OptionSpec s;
    s.name = std::move(name);
    s.help = std::move(help);
    s.kind = Kind::Choice;
    s.defaultValue = std::move(def);
    s.choices = std::move(choices);
    return s;
}

std::string OptionSpec::format(const OptionValue& v) {
    if (const auto* d = std::get_if<double>(&v)) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%g", *d);
        return buf;
    }
    if (const auto* i = std::get_if<int64_t>(&v)) return std::to_string(*i);
    return std::get<std::string>(v);
}

std::string OptionSpec::domain() const {
    switch (kind) {
        case Kind::Real:
            return "a real number in [" + format(min) + ", " + format(max) + "]";
        case Kind::Integer:
            return std::string(powerOfTwo ? "a power of two" : "an integer") + " in [" +
                   format(static_cast<int64_t>(min)) + ", " + format(static_cast<int64_t>(max)) +
                   "]";
        case Kind::Choice:
            break;
    }
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
    return "one of " + list;
}

void OptionSpec::check(const OptionValue& v) const {
    bool ok = false;
    switch (kind) {
        case Kind::Real:
            if (const auto* d = std::get_if<double>(&v))
                ok = std::isfinite(*d) && *d >= min && *d <= max;
            break;
        case Kind::Integer:
            if (const auto* i = std::get_if<int64_t>(&v))
                ok = static_cast<double>(*i) >= min && static_cast<double>(*i) <= max &&
                     (!powerOfTwo || (*i > 0 && (*i & (*i - 1)) == 0));
            break;
        case Kind::Choice:
            if (const auto* w = std::get_if<std::string>(&v))
                for (const auto& c : choices) ok = ok || c == *w;
            break;
    }
    if (!ok) throw Error("--" + name + " " + format(v) + ": expected " + domain());
}

OptionValue OptionSpec::parse(const std::string& text) const {
    auto refuse = [&] {
        throw Error("--" + name + " " + (text.empty() ? "''" : text) + ": expected " + domain());
    };
    OptionValue v = text;
    if (kind == Kind::Real) {
        char* end = nullptr;
        v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0') refuse();
    } else if (kind == Kind::Integer) {
        char* end = nullptr;
        errno = 0;
        const long long i = std::strtoll(text.c_str(), &end, 10);
        if (text.empty() || *end != '\0' || errno == ERANGE) refuse();
        v = static_cast<int64_t>(i);
    }
    try {
        check(v);
    } catch (const Error&) {
        refuse();
    }
    return v;
}

namespace {
template <class T>
const T& typed(const std::map<std::string, OptionValue>& values, const std::string& name,
               const char* kind) {
    auto it = values.find(name);
    if (it == values.end()) throw Error("method option " + name + " is not set");
    const T* v = std::get_if<T>(&it->second);
    if (!v) throw Error("method option " + name + " is not " + kind);
    return *v;
}
}  // namespace

double MethodOptions::real(const std::string& name) const {
    auto it = values_.find(name);
    if (it != values_.end())
        if (const auto* i = std::get_if<int64_t>(&it->second)) return static_cast<double>(*i);
    return typed<double>(values_, name, "a real number");
}

int64_t MethodOptions::integer(const std::string& name) const {
    return typed<int64_t>(values_, name, "an integer");
}

const std::string& MethodOptions::word(const std::string& name) const {
    return typed<std::string>(values_, name, "a word");
}

const OptionSpec* MethodInfo::option(const std::string& n) const {
    for (const auto& o : options)
        if (o.name == n) return &o;
    return nullptr;
}

MethodOptions MethodInfo::resolve(const MethodOptions& given) const {
    MethodOptions out;
    for (const auto& o : options) out.set(o.name, o.defaultValue);
    for (const auto& [n, v] : given.values()) {
        const OptionSpec* spec = option(n);
        if (!spec) throw Error("--" + n + ": not an option of method " + name);
        // Values set in code (tests, benchmarks) are checked as the command line's are.
        OptionValue checked = v;
        if (spec->kind == OptionSpec::Kind::Real && std::holds_alternative<int64_t>(v))
            checked = static_cast<double>(std::get<int64_t>(v));
        const bool kindOk =
            (spec->kind == OptionSpec::Kind::Real && std::holds_alternative<double>(checked)) ||
            (spec->kind == OptionSpec::Kind::Integer && std::holds_alternative<int64_t>(checked)) ||
            (spec->kind == OptionSpec::Kind::Choice &&
             std::holds_alternative<std::string>(checked));
        if (!kindOk) throw Error("--" + n + ": expected " + spec->domain());
        spec->check(checked);
        out.set(n, checked);
    }
    return out;
}

std::vector<AovSpec> MethodInfo::allAovs() const {
    std::vector<AovSpec> all = commonAovs();
    all.insert(all.end(), aovs.begin(), aovs.end());
    return all;
}

std::unique_ptr<Integrator> MethodInfo::create(const MethodOptions& given) const {
    return make(resolve(given));
}

const std::vector<AovSpec>& commonAovs() {
    static const std::vector<AovSpec> aovs = {
        {"cutsize", "nodes in the pixel's final cut(s) (brute force: the pairs summed)",
         [](const PixelResult& r) { return static_cast<float>(r.counters.cutSize); }},
        {"rays", "shadow rays traced for the pixel",
         [](const PixelResult& r) { return static_cast<float>(r.counters.shadowRays); }},
        {"pairs", "(gather, light) pairs or nodes evaluated for the pixel",
         [](const PixelResult& r) { return static_cast<float>(r.counters.pairsEvaluated); }},
    };
    return aovs;
}

void MethodTable::add(MethodInfo m) {
    if (find(m.name)) throw Error("method " + m.name + " is registered twice");
    if (m.counters.size() > static_cast<size_t>(PixelCounters::kMaxMethodCounters))
        throw Error("method " + m.name + " declares more counters than PixelCounters holds");
    methods_.push_back(std::move(m));
}

const MethodInfo* MethodTable::find(const std::string& name) const {
    for (const auto& m : methods_)
        if (m.name == name) return &m;
    return nullptr;
}

const MethodInfo& MethodTable::get(const std::string& name) const {
    if (const MethodInfo* m = find(name)) return *m;
    throw Error("--method " + name + ": unknown method (available: " + names() + ")");
}

std::string MethodTable::names() const {
    std::string out;
    for (const auto& m : methods_) out += (out.empty() ? "" : ", ") + m.name;
    return out;
}

}  // namespace mdlc::integrator
