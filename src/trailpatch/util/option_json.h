// An Options struct to JSON and back through its OptionTable (util/option_table.h): ToJson writes
// every field (groups as objects, inlined groups at the same level, enums by name); the reader
// takes the fields an object has, rejects keys the table does not name, and checks each value
// against its range or choices as it reads it, the error naming the file and the field
// ("config.json: neighbourhood.max_points: expected an integer in 1..1000000, got 0").
#pragma once

#include "trailpatch/util/json_io.h"
#include "trailpatch/util/option_table.h"

namespace trailpatch {

Json OptionFieldsToJson(const void* object, const OptionTable& table);
void UpdateOptionFieldsFromJson(const JsonReader& j, const OptionTable& table, void* object);

template <class T>
Json OptionsToJson(const T& object, const OptionTableOf<T>& table) {
  return OptionFieldsToJson(&object, table);
}
template <class T>
void UpdateOptionsFromJson(const JsonReader& j, const OptionTableOf<T>& table, T* object) {
  UpdateOptionFieldsFromJson(j, table, object);
}

}  // namespace trailpatch
