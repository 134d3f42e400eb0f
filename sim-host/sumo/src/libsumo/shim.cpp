// The C side of sotl-sumo's libsumo backend (src/libsumo/session.rs is the Rust side): SUMO's
// C++ API (libsumo, shipped by PyPI's eclipse-sumo as lib64/libsumocpp.so and
// include/libsumo/) behind a few extern "C" functions, built by build.rs with the `libsumo`
// feature.
//
// - No exception crosses into Rust: every function catches everything and returns 0 for
//   success or 1 for failure, the exception's message then in sotl_ls_error().
// - Strings come as pointer and length (no terminating NUL), so any Rust string passes.
// - The loops and lanes a step reads are registered once as a table of ids and variables;
//   each step reads a table by its number, with no string built per read.
// - While a simulation runs, SUMO's console output (std::cout and std::cerr, which its message
//   handlers write to) goes to the run's log file, as the TCP backend's `sumo` process's does:
//   the Rust side's own output goes to the file descriptors, untouched. While SUMO loads, the
//   standard error descriptor goes to the log too: the libraries SUMO loads with (PROJ's
//   "Cannot find proj.db" on a network with a projection) write there with C's stdio.
// - libsumo holds one simulation per process (its state is global); the Rust side makes sure
//   of one start at a time. A closed simulation can be started again.

#include <libsumo/libsumo.h>

#include <fcntl.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

/// The message of the last failure.
std::string last_error;

/// The log file SUMO's console output goes to, and the streams' own buffers meanwhile.
std::ofstream console;
std::streambuf* saved_out = nullptr;
std::streambuf* saved_err = nullptr;

/// What one entry of a table reads (the codes of src/libsumo/session.rs's `Variable`).
enum Variable : std::uint8_t {
    LANE_VEHICLE_NUMBER = 1,
    LOOP_VEHICLE_NUMBER = 2,
    LOOP_MEAN_SPEED = 3,
};

struct Read {
    std::string id;
    Variable variable;
};

/// The registered tables, cleared when the simulation closes.
std::vector<std::vector<Read>> tables;

/// Runs `f`; a thrown exception becomes 1 and its message.
template <class F>
int guarded(F&& f) noexcept {
    try {
        f();
        return 0;
    } catch (const std::exception& e) {
        try {
            last_error = e.what();
        } catch (...) {
        }
    } catch (...) {
        try {
            last_error = "an exception that is not a std::exception";
        } catch (...) {
        }
    }
    return 1;
}

/// Standard error (descriptor 2) into the file `path` while it lives.
class StderrInto {
public:
    explicit StderrInto(const std::string& path) {
        std::fflush(stderr);
        saved_ = dup(2);
        const int fd = open(path.c_str(), O_WRONLY | O_APPEND);
        if (saved_ >= 0 && fd >= 0) {
            dup2(fd, 2);
        }
        if (fd >= 0) {
            close(fd);
        }
    }
    ~StderrInto() {
        std::fflush(stderr);
        if (saved_ >= 0) {
            dup2(saved_, 2);
            close(saved_);
        }
    }
    StderrInto(const StderrInto&) = delete;
    StderrInto& operator=(const StderrInto&) = delete;

private:
    int saved_ = -1;
};

void restore_console() {
    if (saved_out != nullptr) {
        std::cout.flush();
        std::cout.rdbuf(saved_out);
        saved_out = nullptr;
    }
    if (saved_err != nullptr) {
        std::cerr.flush();
        std::cerr.rdbuf(saved_err);
        saved_err = nullptr;
    }
    if (console.is_open()) {
        console.close();
    }
}

}  // namespace

extern "C" {

/// The message of the last failure (valid until the next call), its length in `len`.
const char* sotl_ls_error(std::size_t* len) noexcept {
    *len = last_error.size();
    return last_error.data();
}

/// Starts `sumo` with the `n` arguments `args` (each `lens[i]` bytes), its console output
/// into the file `log` (`log_len` bytes).
int sotl_ls_start(const char* const* args, const std::size_t* lens, std::size_t n, const char* log,
                  std::size_t log_len) noexcept {
    return guarded([&] {
        std::vector<std::string> cmd{"sumo"};
        for (std::size_t i = 0; i < n; ++i) {
            cmd.emplace_back(args[i], lens[i]);
        }
        const std::string path(log, log_len);
        // Emptied, then appended to: the stream and the descriptor both write at its end.
        console.open(path, std::ios::out | std::ios::trunc);
        console.close();
        console.open(path, std::ios::out | std::ios::app);
        if (!console.is_open()) {
            throw std::runtime_error("cannot write SUMO's log " + path);
        }
        saved_out = std::cout.rdbuf(console.rdbuf());
        saved_err = std::cerr.rdbuf(console.rdbuf());
        const StderrInto loading(path);
        try {
            libsumo::Simulation::start(cmd);
        } catch (...) {
            std::cout.flush();
            std::cerr.flush();
            throw;
        }
        std::cout.flush();
        std::cerr.flush();
    });
}

/// Runs one step (`target` 0), or steps up to `target` seconds.
int sotl_ls_step(double target) noexcept {
    return guarded([&] { libsumo::Simulation::step(target); });
}

/// Sets light `light`'s red-yellow-green state to `state`.
int sotl_ls_set_state(const char* light, std::size_t light_len, const char* state,
                      std::size_t state_len) noexcept {
    return guarded([&] {
        libsumo::TrafficLight::setRedYellowGreenState(std::string(light, light_len),
                                                      std::string(state, state_len));
    });
}

/// Registers a table of `n` reads: id `ids[i]` (`lens[i]` bytes), variable `variables[i]`; its
/// number goes to `table`.
int sotl_ls_define(const char* const* ids, const std::size_t* lens, const std::uint8_t* variables,
                   std::size_t n, std::size_t* table) noexcept {
    return guarded([&] {
        std::vector<Read> reads;
        reads.reserve(n);
        for (std::size_t i = 0; i < n; ++i) {
            const std::uint8_t v = variables[i];
            if (v != LANE_VEHICLE_NUMBER && v != LOOP_VEHICLE_NUMBER && v != LOOP_MEAN_SPEED) {
                throw std::invalid_argument("unknown variable code " + std::to_string(v));
            }
            reads.push_back(Read{std::string(ids[i], lens[i]), static_cast<Variable>(v)});
        }
        tables.push_back(std::move(reads));
        *table = tables.size() - 1;
    });
}

/// Reads table `table` (of `n` entries) into `values`: entry `i` where `wanted` is null or
/// `wanted[i]` is not 0; the others are left as they are.
int sotl_ls_read(std::size_t table, const std::uint8_t* wanted, double* values, std::size_t n) noexcept {
    return guarded([&] {
        if (table >= tables.size() || tables[table].size() != n) {
            throw std::invalid_argument("no table " + std::to_string(table) + " of " + std::to_string(n) +
                                        " reads");
        }
        const std::vector<Read>& reads = tables[table];
        for (std::size_t i = 0; i < n; ++i) {
            if (wanted != nullptr && wanted[i] == 0) {
                continue;
            }
            const Read& r = reads[i];
            switch (r.variable) {
                case LANE_VEHICLE_NUMBER:
                    values[i] = libsumo::Lane::getLastStepVehicleNumber(r.id);
                    break;
                case LOOP_VEHICLE_NUMBER:
                    values[i] = libsumo::InductionLoop::getLastStepVehicleNumber(r.id);
                    break;
                case LOOP_MEAN_SPEED:
                    values[i] = libsumo::InductionLoop::getLastStepMeanSpeed(r.id);
                    break;
            }
        }
    });
}

/// Ends the simulation (SUMO writes its outputs), forgets the tables and gives the console its
/// streams back; harmless when no simulation runs.
int sotl_ls_close() noexcept {
    const int status = guarded([] { libsumo::Simulation::close(); });
    tables.clear();
    restore_console();
    return status;
}

}  // extern "C"
