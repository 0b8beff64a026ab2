// How strongly hachure ends line up across the slope (issue 22): where
// neighbouring lines end at the same place along the slope, their ends read
// as a seam of paper across it. Plain data in, one number out.
#pragma once

#include "render/lines/strokes.h"

namespace penrelief::lines {

struct EndAlignmentParams {
  double penWidthMm = 0.3;
  double acrossMinPen = 0.5;  // neighbours stand more than this across the line (pen widths)...
  double acrossMaxPen = 8.0;  // ...and at most this
  double alongNearPen = 1.0;  // an end this near along the line is aligned with it
  double alongFarPen = 12.0;  // the window the alignment is measured against
  double slotGapPen = 4.0;    // a gap in a slot at most this long (pen widths)
};

struct EndAlignment {
  size_t ends = 0;         // form-line ends inside the drawing (lines go on beyond them)
  size_t nearPairs = 0;    // pairs of such ends within alongNearPen along, across in the band
  size_t farPairs = 0;     // the same within alongFarPen along
  double alignment = 0.0;  // (nearPairs / farPairs) / (alongNear / alongFar): 1 uncorrelated
  // Ends followed in their own slot (within acrossMin) by another line's end
  // within slotGapPen ahead: a white dash in the line of hachures; in a row
  // down a slot they read as a column of dashes.
  size_t slotGaps = 0;
  double lengthMm = 0.0;  // of the form lines
  double SlotGapsPerMetre() const { return lengthMm > 0 ? 1000.0 * slotGaps / lengthMm : 0.0; }
};

// The pair correlation of form-line ends along the line, over neighbours
// across it: for each end whose slope goes on (two other lines pass 2 to 5
// pen widths beyond it, within 4 across: not the drawing's edge, a
// silhouette or the page's), the ends of other lines beside it in the
// band [acrossMin, acrossMax] are counted within alongNear and within
// alongFar along its direction. Ends placed independently along the slope
// give 1; ends in rows across it give up to alongFar / alongNear. Gaps in
// slots are counted over the same ends.
EndAlignment MeasureEndAlignment(const StrokeSet& set, const EndAlignmentParams& params);

}  // namespace penrelief::lines
