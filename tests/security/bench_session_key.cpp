// gustguard-bench-session-key: what one protected RTPS message costs in OpenSSL on this machine,
// done the way Debian's Fast DDS 2.9.1 builtin AES-GCM-GMAC plugin does it
// (AESGCMGMAC_Transform.cpp):
//   session key  HMAC-SHA256 of "SessionKey" | master salt | session id under the master key,
//                through EVP_PKEY_new_mac_key and EVP_DigestSign*. The receiver derives it
//                again for every message it decodes (decode_rtps_message,
//                decode_datawriter_submessage, decode_serialized_payload).
//   gmac         a fresh EVP_CIPHER_CTX, AES-256-GCM init, the message as AAD, final, tag:
//                the signature of one `rtps_protection_kind SIGN` message.
// Figures for docs/benchmarks.md ("DDS Security"), with tests/security/bench_crypto.sh.
//   gustguard-bench-session-key [--count N] [--bytes B]
// stdout: one JSON object, medians and p99s in microseconds and their ratio.
#include <openssl/crypto.h>
#include <openssl/evp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

struct Stats {
  double median_us = 0, p99_us = 0;
};

Stats stats(std::vector<double> t) {
  std::sort(t.begin(), t.end());
  return {t[t.size() / 2], t[std::min(t.size() - 1, t.size() * 99 / 100)]};
}

template <class F>
Stats time_calls(int count, F&& f) {
  std::vector<double> t;
  t.reserve(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i) {
    const auto a = std::chrono::steady_clock::now();
    if (!f(static_cast<uint32_t>(i))) {
      std::fprintf(stderr, "gustguard-bench-session-key: an OpenSSL call failed\n");
      std::exit(1);
    }
    t.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - a).count());
  }
  return stats(std::move(t));
}

bool session_key(const std::array<unsigned char, 32>& master_key,
                 const std::array<unsigned char, 32>& salt, uint32_t session_id,
                 std::array<unsigned char, 32>& out) {
  unsigned char source[10 + 32 + 4];
  std::memcpy(source, "SessionKey", 10);
  std::memcpy(source + 10, salt.data(), 32);
  std::memcpy(source + 42, &session_id, 4);
  EVP_PKEY* key = EVP_PKEY_new_mac_key(EVP_PKEY_HMAC, nullptr, master_key.data(), 32);
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  size_t len = out.size();
  const bool ok = key && ctx && EVP_DigestSignInit(ctx, nullptr, EVP_sha256(), nullptr, key) == 1 &&
                  EVP_DigestSignUpdate(ctx, source, sizeof source) == 1 &&
                  EVP_DigestSignFinal(ctx, nullptr, &len) == 1 &&
                  EVP_DigestSignFinal(ctx, out.data(), &len) == 1;
  EVP_MD_CTX_free(ctx);
  EVP_PKEY_free(key);
  return ok;
}

bool gmac(const std::array<unsigned char, 32>& key, const std::vector<unsigned char>& msg,
          uint32_t n, std::array<unsigned char, 16>& tag) {
  std::array<unsigned char, 12> iv{};
  std::memcpy(iv.data(), &n, 4);
  EVP_CIPHER_CTX* ctx = EVP_CIPHER_CTX_new();
  int len = 0;
  const bool ok =
      ctx && EVP_EncryptInit(ctx, EVP_aes_256_gcm(), key.data(), iv.data()) == 1 &&
      EVP_EncryptUpdate(ctx, nullptr, &len, msg.data(), static_cast<int>(msg.size())) == 1 &&
      EVP_EncryptFinal(ctx, nullptr, &len) == 1 &&
      EVP_CIPHER_CTX_ctrl(ctx, EVP_CTRL_GCM_GET_TAG, 16, tag.data()) == 1;
  EVP_CIPHER_CTX_free(ctx);
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  int count = 20000;
  int bytes = 200;  // about one State sample's RTPS message
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--count" || a == "--bytes") && i + 1 < argc) {
      const int v = std::atoi(argv[++i]);
      if (v <= 0) {
        std::fprintf(stderr, "gustguard-bench-session-key: %s takes a positive integer\n",
                     a.c_str());
        return 2;
      }
      (a == "--count" ? count : bytes) = v;
    } else {
      std::fprintf(stderr, "usage: gustguard-bench-session-key [--count N] [--bytes B]\n");
      return 2;
    }
  }
  std::array<unsigned char, 32> master{}, salt{}, key{};
  for (size_t i = 0; i < 32; ++i) {
    master[i] = static_cast<unsigned char>(i * 7 + 1);
    salt[i] = static_cast<unsigned char>(i * 13 + 5);
  }
  std::vector<unsigned char> msg(static_cast<size_t>(bytes), 0x5a);
  std::array<unsigned char, 16> tag{};
  // Rounds alternate so that a busy moment of the machine hits both.
  Stats sk, gm;
  std::vector<double> skm, gmm;
  for (int round = 0; round < 5; ++round) {
    sk = time_calls(count / 5, [&](uint32_t n) { return session_key(master, salt, n, key); });
    gm = time_calls(count / 5, [&](uint32_t n) { return gmac(key, msg, n, tag); });
    skm.push_back(sk.median_us);
    gmm.push_back(gm.median_us);
  }
  const Stats skr = stats(skm), gmr = stats(gmm);
  std::printf(
      "{\"openssl\": \"%s\", \"count\": %d, \"bytes\": %d,\n"
      " \"session_key_us\": {\"median\": %.3f, \"p99_last_round\": %.3f},\n"
      " \"gmac_us\": {\"median\": %.3f, \"p99_last_round\": %.3f},\n"
      " \"session_key_over_gmac\": %.2f}\n",
      OpenSSL_version(OPENSSL_VERSION), count, bytes, skr.median_us, sk.p99_us, gmr.median_us,
      gm.p99_us, skr.median_us / gmr.median_us);
  return 0;
}
