#include "spectra_group.hpp"

#include <string>
#include <vector>

#include "hdf5_support.hpp"

namespace quadsim::io::detail {

namespace {

/// A 1-D float64 dataset in one chunk with a Fletcher-32 checksum.
void write_vector(H5::Group& group, const char* name, const std::vector<double>& values) {
  const hsize_t size = values.size();
  H5::DSetCreatPropList properties;
  properties.setChunk(1, &size);
  properties.setFletcher32();
  const H5::DataSpace space(1, &size);
  const H5::DataSet dataset =
      group.createDataSet(name, copy_of(H5T_IEEE_F64LE), space, properties);
  if (H5Dwrite(dataset.getId(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) <
      0) {
    throw H5::DataSetIException("write_vector", "H5Dwrite failed");
  }
}

void write_term(H5::Group& spectra, const SpectrumTerm& term) {
  const SpectrumRealisation& r = term.realisation;
  H5::Group group = spectra.createGroup(r.key);
  write_attribute(group, "shape", name_of(kSpectrumShapeNames, term.shape));
  write_attribute(group, "key", r.key);
  write_vector(group, "omega", r.omega);
  write_vector(group, "amplitude", r.amplitude);
  write_vector(group, "phase", r.phase);
}

}  // namespace

void write_spectra(H5::H5File& file, const Scenario& scenario) {
  std::vector<const SpectrumTerm*> terms;
  for (const auto* signals : {&scenario.reference, &scenario.disturbance}) {
    for (const Signal& signal : *signals) {
      for (const SpectrumTerm& term : signal.spectra) terms.push_back(&term);
    }
  }
  if (terms.empty()) return;
  H5::Group spectra = file.createGroup("spectra");
  for (const SpectrumTerm* term : terms) write_term(spectra, *term);
}

}  // namespace quadsim::io::detail
