mural_cc_test(NAME plans_parser_test SRCS parser_test.cc DEPS mural::plans LABELS unit)
