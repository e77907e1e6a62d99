// Fuzz entry points shared by the libFuzzer executables (fuzz_driver.cc) and the corpus replay
// test (test/formats/corpus_replay_test.cc). Each feeds arbitrary bytes to one parser; a
// trailpatch::Error is the expected answer to bad input, anything else (a crash, an ASan report,
// another exception type, a broken invariant -> abort) is a bug.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace trailpatch::fuzz {

using FuzzFunction = void (*)(const uint8_t* data, size_t size);

struct FuzzTarget {
  const char* name;  // Also the corpus folder: test/fuzz/corpus/<name>/.
  FuzzFunction run;
};

// LZF decoder, checked against a plain byte-by-byte reference decoder.
void FuzzLzf(const uint8_t* data, size_t size);
// PCLZF image from bytes (generic, depth16 and rgb24 decoders).
void FuzzPclzf(const uint8_t* data, size_t size);
// PCD header + body (ascii, binary, binary_compressed), then depth image and intrinsics fit.
void FuzzPcd(const uint8_t* data, size_t size);
// TUM rgb/depth lists, accelerometer.txt, groundtruth.txt, the PCLZF XML calibration and
// frame_<ts> names.
void FuzzTumText(const uint8_t* data, size_t size);
// util/csv.h CsvTable::Parse and its typed accessors.
void FuzzCsv(const uint8_t* data, size_t size);
// util/json_io.h ParseJson, JsonReader and Intrinsics::FromJson.
void FuzzJson(const uint8_t* data, size_t size);
// codec/png_codec.h: header, 16-bit depth and 8-bit colour decoders (CRC checks on and off),
// checked against a byte-by-byte reference decoder (zlib uncompress + the spec's filters), and
// re-encoded.
void FuzzPng(const uint8_t* data, size_t size);

const std::vector<FuzzTarget>& AllFuzzTargets();

}  // namespace trailpatch::fuzz
