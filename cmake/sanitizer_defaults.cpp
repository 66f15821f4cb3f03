// Linked into every executable of a sanitizer build (GUSTGUARD_SANITIZE; docs/architecture.md,
// "Sanitizer builds"): the runtime options and suppressions the project's code needs with the
// Debian libraries it links, so that a test, a service started by launch.sh and a hand-started
// one all run with the same ones. Each names why; nothing of the project's own code is
// suppressed. The environment's ASAN_OPTIONS etc. still override these.
extern "C" {

// Fast DDS 2.9.1 deletes some objects through a base pointer of another size (seen in its
// participant teardown): a new_delete_type_mismatch report in the library, not ours.
const char* __asan_default_options() {
  return "new_delete_type_mismatch=0:detect_leaks=1:abort_on_error=0:exitcode=66";
}
const char* __ubsan_default_options() { return "print_stacktrace=1:halt_on_error=1"; }
const char* __tsan_default_options() { return "halt_on_error=1:second_deadlock_stack=1"; }

// Leaks that are the libraries' own, held until exit by singletons.
const char* __lsan_default_suppressions() {
  return "leak:libfastrtps.so\n"
         "leak:libfastcdr.so\n"
         "leak:libipopt.so\n"
         "leak:libcoinmumps.so\n"
         "leak:libyaml-cpp.so\n";
}
}
