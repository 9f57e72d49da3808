// libFuzzer target for the scene parser: any bytes, as a scene file and as one --set value.
// Bad input must end in InputError (exit 2), never a crash, a hang or a sanitizer report; a
// scene that is accepted must survive its own resolved TOML with the same hash.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "sim/error.hpp"
#include "sim/params.hpp"
#include "sim/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const vdwgran::Scene s = vdwgran::parse_scene_text(text, "<fuzz>");
    const vdwgran::Scene back = vdwgran::parse_scene_text(s.to_toml(), "<resolved>");
    if (back.hash() != s.hash()) std::abort();  // the resolved scene is not the scene
    if (s.shift_scale_mode != vdwgran::ShiftScaleMode::energy) vdwgran::derive(s);
  } catch (const vdwgran::InputError&) {
  }
  try {
    vdwgran::parse_scene_text("", "<fuzz>", {text});
    vdwgran::parse_scene_text("", "<fuzz>", {"drive.amplitude_d=" + text});
  } catch (const vdwgran::InputError&) {
  }
  return 0;
}
