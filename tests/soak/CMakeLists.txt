# The short soak (tier and label `soak`): the realtime headline through tests/bench/soak.sh as a
# run without an end (duration_s until_stopped, the gust every 30 s) stopped by SIGTERM after
# 150 s, every service's RSS sampled every 5 s; it fails when a service's RSS grows faster than
# 500 MB per hour after the first minute, when the run fails, or when the stop did not end it as
# a planned end (the last sample recorded, one summary window per gust). The threshold: with the
# whole run kept in memory the logger grew 1700-2028 MB/h; with the record on disk a service's
# memory grows in steps under load and then stays (pools and histories filling to their bounds:
# the plant 5.7 MB once in the one-hour soak, 2.5 MB once in 150 s), and one step of 5.7 MB in
# the middle of the 90 s fitted reads as about 340 MB/h (docs/benchmarks.md, "Soak").
add_test(NAME soak.Headline.RssFlatFor150s
         COMMAND ${CMAKE_SOURCE_DIR}/tests/bench/soak.sh 150 ${CMAKE_BINARY_DIR}/soak/headline
                 --bin ${CMAKE_BINARY_DIR}/bin --max-rss-slope 500 --until-stopped
                 --gust-every 30)
set_tests_properties(soak.Headline.RssFlatFor150s PROPERTIES LABELS soak TIMEOUT 600
                     RUN_SERIAL TRUE)
