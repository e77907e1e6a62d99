#include "py_json.h"

#include "trailpatch/util/error.h"

namespace py = pybind11;

namespace trailpatch::python {

py::object ToPython(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null: return py::none();
    case Json::value_t::boolean: return py::bool_(j.get<bool>());
    case Json::value_t::number_integer: return py::int_(j.get<int64_t>());
    case Json::value_t::number_unsigned: return py::int_(j.get<uint64_t>());
    case Json::value_t::number_float: return py::float_(j.get<double>());
    case Json::value_t::string: return py::str(j.get_ref<const std::string&>());
    case Json::value_t::array: {
      py::list out(j.size());
      for (size_t i = 0; i < j.size(); ++i) out[i] = ToPython(j[i]);
      return std::move(out);
    }
    case Json::value_t::object: {
      py::dict out;
      for (const auto& [k, v] : j.items()) out[py::str(k)] = ToPython(v);
      return std::move(out);
    }
    default: throw Error("internal: a JSON value of type " + std::string(j.type_name()));
  }
}

Json ToJson(py::handle o, const std::string& field) {
  if (o.is_none()) return Json(nullptr);
  if (py::isinstance<py::bool_>(o)) return Json(o.cast<bool>());
  if (py::isinstance<py::int_>(o)) return Json(o.cast<long long>());
  if (py::isinstance<py::float_>(o)) return Json(o.cast<double>());
  if (py::isinstance<py::str>(o)) return Json(o.cast<std::string>());
  if (py::isinstance<py::dict>(o)) {
    Json out = Json::object();
    for (auto [k, v] : o.cast<py::dict>()) {
      if (!py::isinstance<py::str>(k))
        ThrowError("", 0, field, "expected string keys, got " + std::string(py::str(py::repr(k))));
      const std::string key = k.cast<std::string>();
      out[key] = ToJson(v, field.empty() ? key : field + "." + key);
    }
    return out;
  }
  if (py::isinstance<py::list>(o) || py::isinstance<py::tuple>(o) ||
      py::hasattr(o, "tolist")) {  // tolist: NumPy arrays and scalars.
    if (!py::isinstance<py::list>(o) && !py::isinstance<py::tuple>(o))
      return ToJson(o.attr("tolist")(), field);
    Json out = Json::array();
    size_t i = 0;
    for (py::handle v : o) out.push_back(ToJson(v, field + "[" + std::to_string(i++) + "]"));
    return out;
  }
  ThrowError("", 0, field,
             "expected a number, string, bool, list or dict, got " +
                 std::string(py::str(o.get_type().attr("__name__"))));
}

}  // namespace trailpatch::python
