// The running mean of a render's passes and the error estimate that comes with it: per pixel the
// sum and the sum of squares over passes, so the standard error of the mean image is known after
// every pass (pixel variance across passes / passes done). It measures noise only: the bias of a
// photon estimate is the same in every pass's expectation and does not show here (the
// consistency tests measure it; docs/progressive.md).
#pragma once

#include "core/image.h"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace gpm {

struct PassError {
    double rmse = 0;         // estimated RMSE of the mean image (all pixels, RGB channels)
    double relativeRmse = 0; // rmse over the mean image's mean channel value (0 when black)
    bool known = false;      // false before the second pass
};

class PassAccumulator {
public:
    // Every pass must have this size and the same AOV layers. `errorLayers`: the AOV layers whose
    // error is estimated as well as the image's (those missing from the passes are ignored).
    PassAccumulator(int width, int height, std::vector<std::string> errorLayers = {"caustic"});

    // Adds one pass's image (sums in pass order: the mean is bit-identical however the passes
    // were scheduled). Throws std::invalid_argument on a size or layer mismatch.
    void add(const Image& pass);
    uint32_t passes() const { return m_passes; }

    // The mean of the passes added (empty image before the first).
    Image mean() const;
    // The estimated error of mean(): of the image ("" ) or of an error layer.
    PassError error(const std::string& layer = "") const;
    bool hasLayer(const std::string& layer) const;

private:
    struct Layer {
        std::vector<double> sum, sumSq; // sumSq only for the error layers
    };
    static void accumulate(Layer& l, const std::vector<Vec3f>& px, bool squares);
    PassError errorOf(const Layer& l) const;

    int m_width, m_height;
    uint32_t m_passes = 0;
    std::vector<std::string> m_errorLayers;
    Layer m_image;
    std::map<std::string, Layer> m_aovs;
};

} // namespace gpm
