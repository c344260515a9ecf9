// Certificates for TLS tests, made once per test binary with openssl in a temporary folder
// (removed at exit): a CA "ca", a server certificate "server" for 127.0.0.1 / localhost, a
// client certificate "client", both signed by it, and a second CA "other_ca" with a client
// certificate "stranger" nobody trusts. Files: File("server.pem"), File("server.key"), ...
#pragma once

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include <grpcpp/security/credentials.h>
#include <gtest/gtest.h>

namespace mpm::test {

inline std::string ReadText(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class Certificates {
 public:
  static const Certificates& Get() {
    static const Certificates* certs = new Certificates();
    return *certs;
  }
  bool ok() const { return ok_; }
  std::string File(const std::string& name) const { return (dir_ / name).string(); }
  std::string Pem(const std::string& name) const { return ReadText(dir_ / name); }

 private:
  Certificates() {
    dir_ = std::filesystem::temp_directory_path() / ("mpm_test_certs_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    static std::filesystem::path remove_at_exit = dir_;
    std::atexit([] { std::filesystem::remove_all(remove_at_exit); });
    std::ofstream(dir_ / "openssl.cnf")
        << "[req]\ndistinguished_name = dn\nprompt = no\n[dn]\nCN = mpm test\n"
           "[ca]\nbasicConstraints = critical,CA:TRUE\nkeyUsage = critical,keyCertSign,cRLSign\n"
           "subjectKeyIdentifier = hash\n"
           "[server]\nbasicConstraints = CA:FALSE\nkeyUsage = digitalSignature,keyEncipherment\n"
           "extendedKeyUsage = serverAuth\nsubjectAltName = IP:127.0.0.1,DNS:localhost\n"
           "[client]\nbasicConstraints = CA:FALSE\nkeyUsage = digitalSignature,keyEncipherment\n"
           "extendedKeyUsage = clientAuth\n";
    const std::string key = " -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes";
    const std::string cd = "cd '" + dir_.string() + "' && ";
    const auto ca = [&](const std::string& name) {
      return "openssl req -x509 -config openssl.cnf -extensions ca" + key + " -keyout " + name +
             ".key -out " + name + ".pem -days 2 -subj '/CN=" + name + "'";
    };
    const auto leaf = [&](const std::string& name, const std::string& issuer, const std::string& ext,
                          const std::string& cn, int serial) {
      return "openssl req -new -config openssl.cnf" + key + " -keyout " + name + ".key -out " + name +
             ".csr -subj '/CN=" + cn + "' && openssl x509 -req -in " + name + ".csr -CA " + issuer +
             ".pem -CAkey " + issuer + ".key -set_serial " + std::to_string(serial) + " -out " + name +
             ".pem -days 2 -extfile openssl.cnf -extensions " + ext;
    };
    const std::string script = cd + "{ " + ca("ca") + " && " + ca("other_ca") + " && " +
                               leaf("server", "ca", "server", "localhost", 2) + " && " +
                               leaf("client", "ca", "client", "client", 3) + " && " +
                               leaf("stranger", "other_ca", "client", "stranger", 4) +
                               "; } >openssl.log 2>&1";
    ok_ = std::system(script.c_str()) == 0;
    if (!ok_) std::fprintf(stderr, "openssl failed:\n%s\n", ReadText(dir_ / "openssl.log").c_str());
  }
  std::filesystem::path dir_;
  bool ok_ = false;
};

// Declares `certs`; skips the test when openssl could not make them.
#define REQUIRE_CERTS()                                                      \
  const ::mpm::test::Certificates& certs = ::mpm::test::Certificates::Get(); \
  if (!certs.ok()) GTEST_SKIP() << "openssl could not make certificates"

// Client credentials trusting CA `root`, with the client certificate `identity` (none: "").
inline std::shared_ptr<grpc::ChannelCredentials> Tls(const Certificates& c, const std::string& root = "ca",
                                                     const std::string& identity = "") {
  grpc::SslCredentialsOptions o;
  o.pem_root_certs = c.Pem(root + ".pem");
  if (!identity.empty()) {
    o.pem_private_key = c.Pem(identity + ".key");
    o.pem_cert_chain = c.Pem(identity + ".pem");
  }
  return grpc::SslCredentials(o);
}

}  // namespace mpm::test
