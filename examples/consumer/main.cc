// The smallest user of libsvg360: one SVG in, a family of views out.
// Usage: turntable INPUT.svg OUTPUT_DIR [SIZE]
#include <svg360/svg360.h>

#include <cstdlib>
#include <iostream>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: turntable INPUT.svg OUTPUT_DIR [SIZE]\n";
    return 2;
  }
  svg360::FamilyOptions options;
  if (argc > 3) options.size = std::atoi(argv[3]);
  options.force = true;
  const svg360::FamilyResult result = svg360::MakeFamily(argv[1], argv[2], options);
  if (!result.ok) {
    std::cerr << "turntable: " << result.error << "\n";
    return result.bad_input ? 2 : 1;
  }
  std::cout << "svg360 " << svg360::Version() << ": " << result.views << " views, " << result.parts << " parts, "
            << result.paths << " paths in " << argv[2] << "\n";
  return 0;
}
