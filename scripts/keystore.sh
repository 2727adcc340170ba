#!/usr/bin/env bash
# scripts/keystore.sh: the DDS-Security keystore of exohil's processes (issue 22; the facts it
# builds on: ../shared/SECURITY.md, Fast DDS 2.9.1 as Debian ships it).
set -euo pipefail

usage() {
  cat <<'EOF'
usage: scripts/keystore.sh [-k DIR] init [--payload encrypt|none] [--days N]
       scripts/keystore.sh [-k DIR] add NAME [--role ROLE]
       scripts/keystore.sh [-k DIR] check
  The keystore DIR (-k, else EXO_DDS_KEYSTORE) that `--secure DIR` (or EXO_DDS_KEYSTORE) gives
  every exohil program that joins DDS.
  init   two certificate authorities, separate: the identity CA signs the programs'
         certificates, the permissions CA signs nothing but the governance and the permissions
         (with one CA for both, Fast DDS 2.9.1 accepts a participant that signed its own
         permissions); the governance (join access control on, discovery and liveliness
         encrypted, the payload encrypted or not: --payload, default encrypt); and one identity
         per program: sim, controller, record, monitor, push. The CA keys are in DIR/private:
         move them offline once the identities you need exist.
  add    another identity NAME with the permissions of ROLE (default: NAME), one of
           sim         writes exo/sensors, sim/truth(_log), sim/timing, sim/poses; reads exo/command,
                       sim/perturbation
           controller  writes exo/command, exo/status(_log), exo/timing; reads exo/sensors
           record      reads every exo/ and sim/ topic
           monitor     reads every exo/ and sim/ topic; writes sim/perturbation
           push        writes sim/perturbation
  check  an openssl preflight of every identity (Fast DDS names nothing it refuses): the files,
         the CAs separate, each certificate issued by the identity CA and not by the permissions
         CA, in date, matching its key, the governance and permissions signed by the permissions
         CA (as Fast DDS verifies them), each grant naming its certificate's subject. Prints
         one line per problem, naming the file; exit 1 when there is one.
  Layout: DIR/ca/{identity_ca,permissions_ca}.cert.pem, DIR/private/*.key.pem,
  DIR/governance.xml, DIR/governance.p7s, DIR/enclaves/NAME/{cert.pem,key.pem,permissions.xml,
  permissions.p7s}.
EOF
}

die() { echo "keystore.sh: $*" >&2; exit 2; }
dir=${EXO_DDS_KEYSTORE:-}
case "${1:-}" in -h|--help) usage; exit 0 ;; esac
if [ "${1:-}" = -k ]; then [ $# -ge 2 ] || die "-k: expected a directory"; dir=$2; shift 2; fi
cmd=${1:-}
[ -n "$cmd" ] || { usage >&2; exit 2; }
shift
[ -n "$dir" ] || die "no keystore: give -k DIR or set EXO_DDS_KEYSTORE"
command -v openssl > /dev/null || die "openssl is not installed (scripts/setup.sh)"

org="O=exohil lab"
roles="sim controller record monitor push"

# the topics of a role: "publish|subscribe" lists
publishes() {
  case $1 in
    sim) echo "exo/sensors sim/truth sim/truth_log sim/timing sim/poses" ;;
    controller) echo "exo/command exo/status exo/status_log exo/timing" ;;
    monitor | push) echo "sim/perturbation" ;;
    record) echo "" ;;
  esac
}
subscribes() {
  case $1 in
    sim) echo "exo/command sim/perturbation" ;;
    controller) echo "exo/sensors" ;;
    record | monitor) echo "exo/* sim/*" ;;
    push) echo "" ;;
  esac
}

new_key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2> /dev/null; chmod 600 "$1"; }

make_ca() { # NAME CN DAYS
  new_key "$dir/private/$1.key.pem"
  openssl req -x509 -new -key "$dir/private/$1.key.pem" -sha256 -days "$3" -subj "/$org/CN=$2" \
    -addext "basicConstraints=critical,CA:TRUE,pathlen:0" \
    -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" \
    -out "$dir/ca/$1.cert.pem" 2> /dev/null
}

sign() { # IN OUT: signed by the permissions CA the way Fast DDS verifies (-text)
  [ -f "$dir/private/permissions_ca.key.pem" ] ||
    die "$dir/private/permissions_ca.key.pem: missing (the permissions CA's key; put it back to sign)"
  openssl smime -sign -text -md sha256 -in "$1" -out "$2" \
    -signer "$dir/ca/permissions_ca.cert.pem" -inkey "$dir/private/permissions_ca.key.pem"
}

governance() { # PAYLOAD_KIND
  cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- exohil's DDS-Security governance, written by scripts/keystore.sh init -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>NONE</metadata_protection_kind>
          <data_protection_kind>$1</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
}

topics_xml() { # LIST
  local t
  set -f
  for t in $1; do printf '            <topic>%s</topic>\n' "$t"; done
  set +f
}

permissions() { # NAME ROLE SUBJECT
  local pub sub
  pub=$(publishes "$2")
  sub=$(subscribes "$2")
  cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- the permissions of $1 (role $2), written by scripts/keystore.sh add -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
  <permissions>
    <grant name="$1">
      <subject_name>$3</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2099-01-01T00:00:00</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
EOF
  if [ -n "$pub" ]; then
    printf '        <publish><topics>\n%s\n        </topics></publish>\n' "$(topics_xml "$pub")"
  fi
  if [ -n "$sub" ]; then
    printf '        <subscribe><topics>\n%s\n        </topics></subscribe>\n' "$(topics_xml "$sub")"
  fi
  cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
}

add() { # NAME ROLE DAYS
  local name=$1 role=$2 days=$3 e
  [[ $name =~ ^[A-Za-z0-9_-]+$ ]] || die "add: '$name': a name of letters, digits, '-' and '_'"
  [[ " $roles " == *" $role "* ]] || die "add: role '$role': expected one of $roles"
  [ -f "$dir/private/identity_ca.key.pem" ] ||
    die "$dir/private/identity_ca.key.pem: missing (the identity CA's key; put it back to add)"
  e=$dir/enclaves/$name
  [ ! -e "$e" ] || die "add: $e exists already"
  mkdir -p "$e"
  new_key "$e/key.pem"
  openssl req -new -key "$e/key.pem" -subj "/$org/CN=$name" -out "$e/req.csr" 2> /dev/null
  openssl x509 -req -in "$e/req.csr" -CA "$dir/ca/identity_ca.cert.pem" \
    -CAkey "$dir/private/identity_ca.key.pem" -set_serial "0x$(openssl rand -hex 8)" -sha256 \
    -days "$days" -out "$e/cert.pem" \
    -extfile <(printf 'basicConstraints=critical,CA:FALSE\nkeyUsage=critical,digitalSignature\n') 2> /dev/null
  rm -f "$e/req.csr"
  local subject
  subject=$(openssl x509 -in "$e/cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')
  permissions "$name" "$role" "$subject" > "$e/permissions.xml"
  sign "$e/permissions.xml" "$e/permissions.p7s"
  echo "keystore.sh: $name ($role, $subject) in $e"
}

pubkey() { openssl x509 -in "$1" -noout -pubkey 2> /dev/null; }

check() {
  local bad=0 f e name id_ca=$dir/ca/identity_ca.cert.pem perm_ca=$dir/ca/permissions_ca.cert.pem
  problem() { echo "FAIL: $1: $2"; bad=1; }
  for f in "$id_ca" "$perm_ca"; do
    if [ ! -r "$f" ]; then problem "$f" "missing"; continue; fi
    openssl x509 -in "$f" -noout 2> /dev/null || { problem "$f" "not a PEM certificate"; continue; }
    openssl x509 -in "$f" -noout -checkend 0 > /dev/null || problem "$f" "expired"
  done
  [ $bad -eq 0 ] || { echo "keystore.sh check: $dir: the CAs are unusable"; exit 1; }
  if [ "$(pubkey "$id_ca")" = "$(pubkey "$perm_ca")" ]; then
    problem "$perm_ca" "the same key as the identity CA: with one CA for both, Fast DDS 2.9.1 accepts permissions a participant signed itself (make two: keystore.sh init)"
  fi
  for f in "$dir/governance.p7s"; do
    if [ ! -r "$f" ]; then problem "$f" "missing"; continue; fi
    openssl smime -verify -text -CAfile "$perm_ca" -in "$f" -out /dev/null 2> /dev/null ||
      problem "$f" "not signed by ca/permissions_ca.cert.pem with 'openssl smime -sign -text' (as Fast DDS verifies it)"
  done
  local n=0
  for e in "$dir"/enclaves/*/; do
    [ -d "$e" ] || continue
    e=${e%/}
    name=${e##*/}
    n=$((n + 1))
    local missing=0
    for f in cert.pem key.pem permissions.p7s; do
      [ -r "$e/$f" ] || { problem "$e/$f" "missing"; missing=1; }
    done
    [ $missing -eq 0 ] || continue
    if ! openssl x509 -in "$e/cert.pem" -noout 2> /dev/null; then
      problem "$e/cert.pem" "not a PEM certificate"
      continue
    fi
    openssl verify -CAfile "$id_ca" "$e/cert.pem" > /dev/null 2>&1 ||
      problem "$e/cert.pem" "not issued by ca/identity_ca.cert.pem ($(openssl verify -CAfile "$id_ca" "$e/cert.pem" 2>&1 | grep -m1 error || true))"
    if openssl verify -CAfile "$perm_ca" "$e/cert.pem" > /dev/null 2>&1; then
      problem "$e/cert.pem" "issued by the permissions CA, which must sign nothing but the governance and the permissions"
    fi
    openssl x509 -in "$e/cert.pem" -noout -checkend 0 > /dev/null || problem "$e/cert.pem" "expired"
    if [ "$(pubkey "$e/cert.pem")" != "$(openssl pkey -in "$e/key.pem" -pubout 2> /dev/null)" ]; then
      problem "$e/key.pem" "not the key of cert.pem"
    fi
    local content subject grant
    if ! content=$(openssl smime -verify -text -CAfile "$perm_ca" -in "$e/permissions.p7s" 2> /dev/null); then
      problem "$e/permissions.p7s" "not signed by ca/permissions_ca.cert.pem with 'openssl smime -sign -text'"
      continue
    fi
    subject=$(openssl x509 -in "$e/cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')
    grant=$(sed -n 's|.*<subject_name>\(.*\)</subject_name>.*|\1|p' <<< "$content" | head -1)
    [ "$grant" = "$subject" ] ||
      problem "$e/permissions.p7s" "its grant names '$grant', the certificate is '$subject' (RFC 2253 order)"
    [ $bad -ne 0 ] || echo "ok: $name ($subject)"
  done
  [ $n -gt 0 ] || problem "$dir/enclaves" "no identities (keystore.sh add NAME)"
  if [ $bad -ne 0 ]; then echo "keystore.sh check: $dir: problems found"; exit 1; fi
  echo "keystore.sh check: $dir: $n identities ok"
}

case "$cmd" in
  init)
    payload=ENCRYPT days=3650
    while [ $# -gt 0 ]; do
      case $1 in
        --payload)
          case ${2:-} in encrypt) payload=ENCRYPT ;; none) payload=NONE ;; *) die "--payload: expected encrypt or none" ;; esac
          shift 2 ;;
        --days) [[ ${2:-} =~ ^[0-9]+$ ]] || die "--days: expected a number of days"; days=$2; shift 2 ;;
        *) die "init: unknown option '$1'" ;;
      esac
    done
    [ ! -e "$dir/ca" ] || die "init: $dir has a keystore already (ca/)"
    mkdir -p "$dir/ca" "$dir/private" "$dir/enclaves"
    chmod 700 "$dir/private"
    make_ca identity_ca "exohil identity CA" "$days"
    make_ca permissions_ca "exohil permissions CA" "$days"
    governance "$payload" > "$dir/governance.xml"
    sign "$dir/governance.xml" "$dir/governance.p7s"
    for r in $roles; do add "$r" "$r" "$days" > /dev/null; done
    echo "keystore.sh: $dir: two CAs, governance (payload ${payload,,}), identities: $roles"
    echo "keystore.sh: the CA keys are in $dir/private: keep them offline once the identities exist"
    ;;
  add)
    [ $# -ge 1 ] || die "add: expected a NAME"
    name=$1 role=$1
    shift
    while [ $# -gt 0 ]; do
      case $1 in
        --role) role=${2:-}; shift 2 ;;
        *) die "add: unknown option '$1'" ;;
      esac
    done
    [ -d "$dir/ca" ] || die "$dir: no keystore (keystore.sh init first)"
    add "$name" "$role" 730
    ;;
  check) check ;;
  *) usage >&2; exit 2 ;;
esac
