// Fuzz harness for the state CSV reader (io/state_csv.hpp). The first byte chooses the
// dimension (1, 2 or 3), the rest is the file. Every input either parses or raises
// InputError; a parsed state written with write_state_csv must parse back to the same
// doubles bit for bit (the format's round-trip promise).
#include "fuzz_common.hpp"
#include "vibrobed/io/state_csv.hpp"

#include <cstring>
#include <variant>

namespace {

using namespace vibrobed;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <int Dim> void check_round_trip(const ParticleState<Dim>& s) {
    const std::string text = write_state_csv(s, {"# round trip"});
    const StateFile again = parse_state_csv(text, Dim, "round trip");
    const auto& t = std::get<ParticleState<Dim>>(again.state);
    if (t.size() != s.size()) fuzz::finding("round trip changed the number of beads");
    for (std::size_t i = 0; i < s.size(); ++i) {
        for (int k = 0; k < Dim; ++k)
            if (!same_bits(s.position[i][k], t.position[i][k]) ||
                !same_bits(s.velocity[i][k], t.velocity[i][k]))
                fuzz::finding("round trip changed a position or velocity");
        if (!same_bits(s.diameter[i], t.diameter[i])) fuzz::finding("round trip changed a diameter");
        if (s.spin.size() != t.spin.size()) fuzz::finding("round trip changed the spin columns");
        if (!s.spin.empty())
            for (std::size_t k = 0; k < s.spin[i].size(); ++k)
                if (!same_bits(s.spin[i][k], t.spin[i][k]))
                    fuzz::finding("round trip changed a spin");
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    const int dim = 1 + data[0] % 3;
    const auto text = fuzz::as_text(data + 1, size - 1);
    fuzz::expect_input_errors_only([&] {
        const StateFile f = parse_state_csv(text, dim, "fuzz.csv");
        if (f.beads == 0) fuzz::finding("a state without beads was accepted");
        std::visit([](const auto& s) { check_round_trip(s); }, f.state);
    });
    return 0;
}
