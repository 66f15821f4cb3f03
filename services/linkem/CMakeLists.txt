# gustguard-linkem: the link emulator on the veth between two network namespaces (NFQUEUE through
# libnetfilter-queue, or the kernel's netem where it has one). Not a DDS service. A required part
# of the build: deploy/install-deps.sh installs iptables and libnetfilter-queue-dev.
pkg_check_modules(NETFILTER_QUEUE REQUIRED IMPORTED_TARGET libnetfilter_queue)
add_executable(gustguard-linkem main.cpp emulator.cpp host.cpp nfqueue_link.cpp netem_link.cpp)
target_link_libraries(gustguard-linkem PRIVATE gg_linkem PkgConfig::NETFILTER_QUEUE spdlog::spdlog
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
