// lambda_arm.hpp: a small C++17 RAII wrapper around an FMI 2.0 Co-Simulation
// FMU (written for LambdaArm.fmu, works for any FMI 2.0 CS FMU with Real
// variables).
//
//   lambda_arm::Fmu fmu("path/to/unzipped/LambdaArm");   // dlopen + dlsym
//   lambda_arm::Instance arm(fmu, "arm");                 // fmi2Instantiate
//   arm.setup_experiment(0.0);                            // no stop time
//   arm.enter_initialization_mode(); arm.exit_initialization_mode();
//   arm.set(fmu.vr("biceps_long.lambda"), 0.26);
//   arm.do_step(t, 0.001);
//   double x = arm.get(fmu.vr("hand.x"));
//   // ~Instance() calls fmi2FreeInstance, ~Fmu() dlcloses the library.
//
// Every fmi2 status other than fmi2OK throws lambda_arm::fmi_error, which
// carries the status, the call and the FMU's last log message (captured by
// the logger callback through componentEnvironment).
//
// The FMI types and signatures are those of the standard headers
// (fmi2TypesPlatform.h, fmi2FunctionTypes.h), repeated here so the wrapper
// needs nothing but a C++17 compiler and libdl.
#ifndef LAMBDA_ARM_HPP
#define LAMBDA_ARM_HPP

#include <dlfcn.h>

#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace lambda_arm {

// ---- fmi2TypesPlatform.h / fmi2FunctionTypes.h ----
extern "C" {
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String,
                                   fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);
typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory freeMemory;
    fmi2StepFinished stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;
typedef const char *fmi2GetVersionTYPE(void);
typedef fmi2Component fmi2InstantiateTYPE(fmi2String, fmi2Type, fmi2String, fmi2String,
                                          const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef void fmi2FreeInstanceTYPE(fmi2Component);
typedef fmi2Status fmi2SetupExperimentTYPE(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real,
                                           fmi2Boolean, fmi2Real);
typedef fmi2Status fmi2ComponentOnlyTYPE(fmi2Component);
typedef fmi2Status fmi2GetRealTYPE(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
typedef fmi2Status fmi2SetRealTYPE(fmi2Component, const fmi2ValueReference[], size_t,
                                   const fmi2Real[]);
typedef fmi2Status fmi2DoStepTYPE(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
}

inline const char *status_name(fmi2Status s) {
    switch (s) {
    case fmi2OK: return "fmi2OK";
    case fmi2Warning: return "fmi2Warning";
    case fmi2Discard: return "fmi2Discard";
    case fmi2Error: return "fmi2Error";
    case fmi2Fatal: return "fmi2Fatal";
    case fmi2Pending: return "fmi2Pending";
    }
    return "(not an fmi2Status)";
}

// A call that returned anything but fmi2OK.
class fmi_error : public std::runtime_error {
public:
    fmi_error(fmi2Status status, std::string call, std::string log)
        : std::runtime_error(call + " returned " + status_name(status) +
                             (log.empty() ? std::string() : ": " + log)),
          status_(status), call_(std::move(call)), log_(std::move(log)) {}
    fmi2Status status() const { return status_; }
    const std::string &call() const { return call_; }
    // The FMU's last log message before the failing call returned ("" if none).
    const std::string &log() const { return log_; }

private:
    fmi2Status status_;
    std::string call_;
    std::string log_;
};

// The loaded FMU: the shared library (dlopen), its fmi2 functions (dlsym by
// name) and modelDescription.xml (for the GUID and the value references).
class Fmu {
public:
    // `dir` is the unzipped FMU: modelDescription.xml, binaries/linux64/<id>.so.
    explicit Fmu(const std::string &dir) {
        char real[4096];
        if (!realpath(dir.c_str(), real)) throw std::runtime_error("no FMU directory " + dir);
        dir_ = real;
        std::ifstream in(dir_ + "/modelDescription.xml", std::ios::binary);
        if (!in) throw std::runtime_error("cannot read " + dir_ + "/modelDescription.xml");
        std::ostringstream ss;
        ss << in.rdbuf();
        xml_ = ss.str();
        guid_ = root_attr("guid");
        std::string cs = element("<CoSimulation");
        std::string id = attr(cs, "modelIdentifier");
        std::string so = dir_ + "/binaries/linux64/" + id + ".so";
        lib_ = dlopen(so.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!lib_) throw std::runtime_error(std::string("dlopen: ") + dlerror());
        try {
            resolve(GetVersion, "fmi2GetVersion");
            resolve(Instantiate, "fmi2Instantiate");
            resolve(FreeInstance, "fmi2FreeInstance");
            resolve(SetupExperiment, "fmi2SetupExperiment");
            resolve(EnterInitializationMode, "fmi2EnterInitializationMode");
            resolve(ExitInitializationMode, "fmi2ExitInitializationMode");
            resolve(Terminate, "fmi2Terminate");
            resolve(Reset, "fmi2Reset");
            resolve(GetReal, "fmi2GetReal");
            resolve(SetReal, "fmi2SetReal");
            resolve(DoStep, "fmi2DoStep");
            if (std::string(GetVersion()) != "2.0")
                throw std::runtime_error(std::string("fmi2GetVersion() = ") + GetVersion());
        } catch (...) {
            dlclose(lib_);
            throw;
        }
    }
    ~Fmu() {
        if (lib_) dlclose(lib_);
    }
    Fmu(const Fmu &) = delete;
    Fmu &operator=(const Fmu &) = delete;

    const std::string &guid() const { return guid_; }
    std::string resources_uri() const { return "file://" + dir_ + "/resources"; }

    // The value reference of the variable called `name` (throws if unknown).
    fmi2ValueReference vr(const std::string &name) const {
        std::string key = "name=\"" + name + "\"";
        size_t hit = xml_.find(key);
        if (hit == std::string::npos) throw std::runtime_error("no variable named " + name);
        size_t start = xml_.rfind('<', hit);
        size_t end = xml_.find('>', hit);
        std::string el = xml_.substr(start, end - start);
        return static_cast<fmi2ValueReference>(std::stoul(attr(el, "valueReference")));
    }

    fmi2GetVersionTYPE *GetVersion = nullptr;
    fmi2InstantiateTYPE *Instantiate = nullptr;
    fmi2FreeInstanceTYPE *FreeInstance = nullptr;
    fmi2SetupExperimentTYPE *SetupExperiment = nullptr;
    fmi2ComponentOnlyTYPE *EnterInitializationMode = nullptr;
    fmi2ComponentOnlyTYPE *ExitInitializationMode = nullptr;
    fmi2ComponentOnlyTYPE *Terminate = nullptr;
    fmi2ComponentOnlyTYPE *Reset = nullptr;
    fmi2GetRealTYPE *GetReal = nullptr;
    fmi2SetRealTYPE *SetReal = nullptr;
    fmi2DoStepTYPE *DoStep = nullptr;

private:
    template <typename F> void resolve(F *&f, const char *name) {
        void *sym = dlsym(lib_, name);
        if (!sym) throw std::runtime_error(std::string("missing symbol ") + name);
        std::memcpy(&f, &sym, sizeof sym);
    }
    std::string element(const std::string &open) const {
        size_t a = xml_.find(open);
        if (a == std::string::npos) throw std::runtime_error("modelDescription.xml has no " + open);
        return xml_.substr(a, xml_.find('>', a) - a);
    }
    std::string root_attr(const std::string &name) const {
        return attr(element("<fmiModelDescription"), name);
    }
    static std::string attr(const std::string &el, const std::string &name) {
        std::string key = " " + name + "=\"";
        size_t a = el.find(key);
        if (a == std::string::npos) throw std::runtime_error("no attribute " + name);
        a += key.size();
        return el.substr(a, el.find('"', a) - a);
    }

    std::string dir_, xml_, guid_;
    void *lib_ = nullptr;
};

// One FMU instance (fmi2Component); freed by the destructor.
class Instance {
public:
    Instance(const Fmu &fmu, const std::string &name, bool verbose = false)
        : fmu_(fmu), sink_(new Sink{name, verbose, ""}) {
        callbacks_.logger = &Instance::logger;
        callbacks_.allocateMemory = std::calloc;
        callbacks_.freeMemory = std::free;
        callbacks_.stepFinished = nullptr;
        callbacks_.componentEnvironment = sink_.get();
        c_ = fmu_.Instantiate(name.c_str(), fmi2CoSimulation, fmu_.guid().c_str(),
                              fmu_.resources_uri().c_str(), &callbacks_, 0,
                              1 /* loggingOn: the messages fmi_error carries */);
        if (!c_) throw fmi_error(fmi2Error, "fmi2Instantiate", sink_->last);
    }
    ~Instance() {
        if (c_) fmu_.FreeInstance(c_);
    }
    Instance(const Instance &) = delete;
    Instance &operator=(const Instance &) = delete;

    // stop = NaN: no stop time.
    void setup_experiment(double start, double stop = std::numeric_limits<double>::quiet_NaN()) {
        bool defined = stop == stop;
        check(fmu_.SetupExperiment(c_, 0, 0.0, start, defined ? 1 : 0, defined ? stop : 0.0),
              "fmi2SetupExperiment");
    }
    void enter_initialization_mode() {
        check(fmu_.EnterInitializationMode(c_), "fmi2EnterInitializationMode");
    }
    void exit_initialization_mode() {
        check(fmu_.ExitInitializationMode(c_), "fmi2ExitInitializationMode");
    }
    void terminate() { check(fmu_.Terminate(c_), "fmi2Terminate"); }
    void reset() { check(fmu_.Reset(c_), "fmi2Reset"); }
    void do_step(double t, double h) { check(fmu_.DoStep(c_, t, h, 1), "fmi2DoStep"); }

    double get(fmi2ValueReference vr) {
        double v = 0.0;
        check(fmu_.GetReal(c_, &vr, 1, &v), "fmi2GetReal");
        return v;
    }
    std::vector<double> get(const std::vector<fmi2ValueReference> &vrs) {
        std::vector<double> v(vrs.size());
        check(fmu_.GetReal(c_, vrs.data(), vrs.size(), v.data()), "fmi2GetReal");
        return v;
    }
    void set(fmi2ValueReference vr, double v) {
        check(fmu_.SetReal(c_, &vr, 1, &v), "fmi2SetReal");
    }
    void set(const std::vector<fmi2ValueReference> &vrs, const std::vector<double> &v) {
        if (vrs.size() != v.size()) throw std::invalid_argument("set: sizes differ");
        check(fmu_.SetReal(c_, vrs.data(), vrs.size(), v.data()), "fmi2SetReal");
    }

    // The FMU's last log message ("" if it logged nothing yet).
    const std::string &last_log() const { return sink_->last; }
    fmi2Component raw() const { return c_; }

private:
    struct Sink {
        std::string name;
        bool verbose;
        std::string last;
    };

    void check(fmi2Status s, const char *call) {
        if (s != fmi2OK) throw fmi_error(s, call, sink_->last);
    }

    static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                       fmi2String category, fmi2String message, ...) {
        Sink *sink = static_cast<Sink *>(env);
        char buf[2048];
        va_list ap;
        va_start(ap, message);
        std::vsnprintf(buf, sizeof buf, message ? message : "(null)", ap);
        va_end(ap);
        if (!sink) {
            std::fprintf(stderr, "[%s] %s\n", instance ? instance : "?", buf);
            return;
        }
        sink->last = buf;
        if (sink->verbose || status != fmi2OK)
            std::fprintf(stderr, "[%s %s %s] %s\n", instance ? instance : "?", status_name(status),
                         category ? category : "?", buf);
    }

    const Fmu &fmu_;
    std::unique_ptr<Sink> sink_;
    fmi2CallbackFunctions callbacks_{};
    fmi2Component c_ = nullptr;
};

}  // namespace lambda_arm

#endif
