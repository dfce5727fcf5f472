#pragma once
// The problem file's `devices` list (docs/problem-files.md, "Devices"; docs/model.md 17):
// reading and validating each device, its objective terms "<device>.<field>", its
// requirements (constraints.device_min / device_max) and its resolved form.
#include <optional>
#include <string>
#include <vector>

#include "stplace/problem/json_reader.hpp"
#include "stplace/problem/problem.hpp"

namespace stplace {

/// Reads `devices` (may be absent) into p.devices and the relays it needs into
/// p.flight.relays. Names must differ from each other and from the trackers'.
void read_devices(const json* value, Problem& p);

/// The device term a key "<device name>.<field>" names, or nothing when the key has no
/// dot (a tracker term); throws InputError at `path` for an unknown device or field.
std::optional<ObjectiveTerm> read_device_term(const std::string& key, double weight,
                                              const Problem& p, const std::string& path);

/// constraints.device_min and constraints.device_max: {"<device>.<field>": bound}.
void read_device_requirements(const ObjectReader& constraints, Problem& p);

/// Each solar panel's `part` resolved to a part of spacecraft.parts (after they are read):
/// its normal then turns with that part (docs/model.md 20). Throws InputError naming
/// devices[i].part for a part the problem does not have.
void resolve_device_parts(Problem& p);

/// The devices with every default filled in, in the file's units.
json devices_resolved_json(const Problem& p);

/// Inputs that are valid but almost surely not meant (problem_warnings adds them).
std::vector<std::string> device_warnings(const Problem& p);

}  // namespace stplace
