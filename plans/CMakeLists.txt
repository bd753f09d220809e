# MuRAL-PL: the plan model, parser, validator, printer, merge and stats -> mural_plans.
mural_cc_library(NAME plans
  SRCS
    model.cc
    internal/lexer.cc
    parser.cc
    validate.cc
    printer.cc
    merge.cc
    stats.cc
    proto_convert.cc
  PUBLIC_DEPS
    mural::base
    mural::proto
    absl::status
    absl::statusor
    absl::strings
  DEPS
    absl::str_format
    absl::flat_hash_map
    OpenSSL::Crypto
)
