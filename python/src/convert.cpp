#include "bindings.hpp"

#include "vibrobed/core/error.hpp"
#include "vibrobed/io/scenario_toml.hpp"

#include <atomic>
#include <csignal>
#include <limits>
#include <fmt/format.h>
#include <thread>

namespace vibrobed::python {

nlohmann::json to_json(const py::handle& v) {
    if (v.is_none()) return nullptr;
    if (py::isinstance<py::bool_>(v)) return v.cast<bool>();
    if (py::isinstance<py::int_>(v)) {
        // TOML integers are 64-bit signed: a larger one is bad input, not a cast failure.
        int overflow = 0;
        const long long x = PyLong_AsLongLongAndOverflow(v.ptr(), &overflow);
        if (overflow != 0)
            throw InputError(fmt::format("{} is not a scenario integer: it must be within "
                                         "-2^63 .. 2^63 - 1",
                                         py::repr(v).cast<std::string>()));
        return static_cast<std::int64_t>(x);
    }
    if (py::isinstance<py::float_>(v)) return v.cast<double>();
    if (py::isinstance<py::str>(v)) return v.cast<std::string>();
    if (py::hasattr(v, "__fspath__")) return py::module_::import("os").attr("fspath")(v).cast<std::string>();
    if (py::isinstance<py::dict>(v)) {
        nlohmann::json o = nlohmann::json::object();
        for (const auto& [k, x] : v.cast<py::dict>()) {
            if (!py::isinstance<py::str>(k))
                throw py::type_error(fmt::format("dict keys must be strings, not {}",
                                                 py::str(py::type::of(k)).cast<std::string>()));
            o[k.cast<std::string>()] = to_json(x);
        }
        return o;
    }
    if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
        nlohmann::json a = nlohmann::json::array();
        for (const auto& x : v) a.push_back(to_json(x));
        return a;
    }
    // numpy arrays (of any shape but scalars) as lists; numpy scalars and other numbers:
    // integers by __index__, reals by __float__.
    const auto object = py::reinterpret_borrow<py::object>(v);
    if (py::hasattr(v, "tolist") && py::hasattr(v, "ndim") && py::int_(v.attr("ndim")).cast<int>() > 0)
        return to_json(v.attr("tolist")());
    if (py::hasattr(v, "__index__")) return py::int_(object).cast<std::int64_t>();
    if (py::hasattr(v, "__float__")) return py::float_(object).cast<double>();
    if (py::hasattr(v, "tolist")) return to_json(v.attr("tolist")()); // numpy arrays
    throw py::type_error(fmt::format("{} is not a scenario value (number, string, boolean, list "
                                     "or dict)",
                                     py::repr(v).cast<std::string>()));
}

py::object to_python(const nlohmann::json& j) {
    switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    case nlohmann::json::value_t::string: return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
        py::list l;
        for (const auto& x : j) l.append(to_python(x));
        return l;
    }
    case nlohmann::json::value_t::object: {
        py::dict d;
        for (const auto& [k, x] : j.items()) d[py::str(k)] = to_python(x);
        return d;
    }
    default: break;
    }
    return py::none();
}

py::array vector_view(const std::vector<double>& v, const py::handle& owner) {
    py::array a(py::dtype::of<double>(), {static_cast<py::ssize_t>(v.size())},
                {static_cast<py::ssize_t>(sizeof(double))}, v.data(), owner);
    py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return a;
}

void Interruptible::poll(const std::function<void()>& with_gil) {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(50)) return;
    last_ = now;
    py::gil_scoped_acquire gil;
    if (pending_) return;
    if (PyErr_CheckSignals() != 0) {
        pending_.emplace(); // fetches the KeyboardInterrupt (or whatever a handler raised)
        token_.request(SIGINT);
        return;
    }
    if (!with_gil) return;
    try {
        with_gil();
    } catch (py::error_already_set& e) {
        pending_.emplace(std::move(e));
        token_.request(1);
    }
}

std::exception_ptr run_polling(Interruptible& interrupt, const std::function<void()>& work,
                               const std::function<void()>& with_gil) {
    std::exception_ptr failure;
    py::gil_scoped_release release;
    std::atomic<bool> done{false};
    std::thread worker([&] {
        try {
            work();
        } catch (...) {
            failure = std::current_exception();
        }
        done = true;
    });
    while (!done) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        interrupt.poll(with_gil);
    }
    worker.join();
    return failure;
}

void Interruptible::rethrow_pending() {
    if (!pending_) return;
    py::error_already_set e = std::move(*pending_);
    pending_.reset();
    throw e;
}

py::dict profile_columns(const ProfileTable& t) {
    const auto n = static_cast<py::ssize_t>(t.size());
    const auto column = [n](const std::vector<double>& v) { return py::array_t<double>(n, v.data()); };
    const auto unknown_as_nan = [n](const std::vector<std::optional<double>>& v) {
        py::array_t<double> a(n);
        for (py::ssize_t k = 0; k < n; ++k)
            a.mutable_at(k) = v[static_cast<std::size_t>(k)].value_or(
                std::numeric_limits<double>::quiet_NaN());
        return a;
    };
    py::dict d;
    d["h"] = column(t.h);
    d["rho"] = column(t.rho);
    d["h_over_hcm"] = column(t.h_over_hcm);
    d["rho_over_rho0"] = column(t.rho_over_rho0);
    d["T"] = unknown_as_nan(t.T);
    d["T_h"] = unknown_as_nan(t.T_h);
    d["T_z"] = unknown_as_nan(t.T_z);
    return d;
}

} // namespace vibrobed::python
