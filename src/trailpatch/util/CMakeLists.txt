trailpatch_add_library(trailpatch_util
  SRCS error.cc atomic_file.cc hash.cc json_io.cc option_table.cc option_json.cc csv.cc strings.cc arg_parser.cc progress.cc
    file_lock.cc
  PUBLIC_DEPS nlohmann_json::nlohmann_json Threads::Threads)
