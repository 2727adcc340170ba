// dds/include/exo/dds/security.hpp: DDS-Security (opt-in) for exohil's participants: a keystore
// made by scripts/keystore.sh, and which identity (enclave) of it a program joins with.
// Fast DDS 2.9.1 refuses a bad keystore silently ("Cannot create participant due to
// initialization error"), so check_keystore() reads the enclave's files with OpenSSL first, as
// Fast DDS will, and names the file and what is wrong. Facts: ../shared/SECURITY.md.
#pragma once
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace exo::dds {

struct Security {
  std::string keystore;  ///< the keystore folder (scripts/keystore.sh init)
  std::string enclave;   ///< the identity in it: enclaves/<enclave>/
};

/// The keystore of a program: --secure DIR if given, else EXO_DDS_KEYSTORE, else none (plain).
[[nodiscard]] std::optional<std::string> resolve_keystore(const std::optional<std::string>& option);

/// Every participant this process makes afterwards (unless it is given its own) joins with this
/// identity; nullopt: plain DDS. Call once, before the first participant.
void set_process_security(std::optional<Security> security);
[[nodiscard]] const std::optional<Security>& process_security();

/// Reads the enclave's certificate, key and permissions and the keystore's CAs and governance as
/// Fast DDS will, and throws DdsError naming the file and the problem: a file missing or not
/// PEM; one CA for identity and permissions (2.9.1 then accepts self-signed permissions); a
/// certificate not issued by the identity CA, issued by the permissions CA, out of date or not
/// matching its key; a governance or permissions document not signed by the permissions CA with
/// "openssl smime -sign -text"; a grant that names another subject.
void check_keystore(const Security& security);

/// The participant properties of ../shared/SECURITY.md for the enclave (absolute file:// URIs).
[[nodiscard]] std::vector<std::pair<std::string, std::string>> security_properties(
    const Security& security);

}  // namespace exo::dds
