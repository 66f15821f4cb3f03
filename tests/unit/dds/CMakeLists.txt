# The DDS side's pure parts: the field tables generated from the IDL, the conversions and the
# validation of samples (no participant, no process).
gg_add_test(test_dds unit SOURCES test_fields.cpp test_convert.cpp test_guard.cpp test_sample_envelope.cpp
            test_journal.cpp
            LIBS gg_dds gg_test_support)
