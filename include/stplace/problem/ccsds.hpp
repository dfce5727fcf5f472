#pragma once
// CCSDS Navigation Data Messages in their KVN text form: the Orbit Ephemeris Message
// (OEM, CCSDS 502.0-B) and the Attitude Ephemeris Message (AEM, CCSDS 504.0-B), read
// into the model's frame and time (orbit.oem_file, attitude.aem_file) and written from a
// simulated flight (timeline --oem, --aem). docs/ccsds.md says what is accepted.
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "stplace/model/dynamics/ephemeris.hpp"
#include "stplace/model/environment/time.hpp"

namespace stplace {

/// What an OEM held, in I and s after `epoch`.
struct OemContents {
  std::shared_ptr<const OrbitEphemeris> ephemeris;
  std::string object_name, ref_frame, time_system;
  std::size_t records = 0;
  std::vector<std::string> notes;  ///< choices made for the user (a default interpolation)
  std::string sha256;              ///< of the file's bytes (read_oem; "" from parse_oem)
};

/// Reads an OEM file. Errors are InputError(key_path, "FILE line N: what is wrong"):
/// a malformed line, an unknown frame, centre or time system, times not increasing, too
/// few records for the interpolation asked for.
OemContents read_oem(const std::string& path, const Epoch& epoch, std::size_t max_bytes,
                     const std::string& key_path = "orbit.oem_file");
/// The same from text (`name` stands for the file in messages).
OemContents parse_oem(const std::string& text, const std::string& name, const Epoch& epoch,
                      const std::string& key_path = "orbit.oem_file");

/// What an AEM held: the body-to-I attitude, s after `epoch`.
struct AemContents {
  std::shared_ptr<const AttitudeEphemeris> ephemeris;
  std::string object_name, inertial_frame, body_frame, time_system;
  std::size_t records = 0;
  std::vector<std::string> notes;
  std::string sha256;  ///< of the file's bytes (read_aem; "" from parse_aem)
};

AemContents read_aem(const std::string& path, const Epoch& epoch, std::size_t max_bytes,
                     const std::string& key_path = "attitude.aem_file");
AemContents parse_aem(const std::string& text, const std::string& name, const Epoch& epoch,
                      const std::string& key_path = "attitude.aem_file");

/// An OEM (version 2.0, EME2000, UTC, km and km/s, Lagrange of degree 7) of records in I.
std::string oem_text(const std::vector<OrbitRecord>& records_I, const Epoch& epoch,
                     const std::string& object_name, const std::string& comment);
/// An AEM (version 1.0, EME2000 to SC_BODY_1, A2B, scalar-first quaternions, UTC).
std::string aem_text(const std::vector<AttitudeRecord>& records_I, const Epoch& epoch,
                     const std::string& object_name, const std::string& comment);

}  // namespace stplace
