// The PDF form of the tag sheets (tag_sheet.h), through cairo's PDF surface.
// cairo works in PostScript points (1/72 in); the drawing is scaled to
// millimetres, so that the plan's figures are drawn as they are.
#include <cairo-pdf.h>
#include <cairo.h>

#include "dltsync/markers/tag_sheet.h"

namespace dltsync {
namespace {

constexpr double kPointsPerMm = 72.0 / 25.4;

cairo_status_t AppendTo(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

void DrawText(cairo_t* cr, double x_mm, double y_mm, double size_mm, const std::string& text) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size_mm);
  cairo_move_to(cr, x_mm, y_mm);
  cairo_show_text(cr, text.c_str());
}

// One tag: its black cells as one path, filled once (so that adjacent cells
// leave no seam when rasterised), its cutting outline, its label.
void DrawTag(cairo_t* cr, const TagFamily& family, const TagSheetPlan& plan, const PlacedTag& tag) {
  int total = 0, at_border = 0;
  const std::vector<unsigned char> cells = family.Pattern(tag.id, &total, &at_border);
  cairo_set_source_rgb(cr, 0, 0, 0);
  for (int r = 0; r < total; ++r)
    for (int c = 0; c < total; ++c)
      if (cells[static_cast<size_t>(r) * total + c] == 0)
        cairo_rectangle(cr, tag.x_mm + c * plan.cell_mm, tag.y_mm + r * plan.cell_mm, plan.cell_mm, plan.cell_mm);
  cairo_fill(cr);
  cairo_set_source_rgb(cr, 0.73, 0.73, 0.73);
  cairo_set_line_width(cr, 0.2);
  cairo_rectangle(cr, tag.x_mm, tag.y_mm, plan.plate_mm, plan.plate_mm);
  cairo_stroke(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  DrawText(cr, tag.x_mm, tag.y_mm + plan.plate_mm + 4.5, 3.2, TagLabel(plan, tag.id));
}

}  // namespace

bool FormatTagSheetsPdf(const TagFamily& family, const TagSheetPlan& plan, std::string* pdf, std::string* error) {
  pdf->clear();
  cairo_surface_t* surface =
      cairo_pdf_surface_create_for_stream(AppendTo, pdf, plan.page_w_mm * kPointsPerMm, plan.page_h_mm * kPointsPerMm);
  cairo_t* cr = cairo_create(surface);
  cairo_scale(cr, kPointsPerMm, kPointsPerMm);
  for (size_t page = 0; page < plan.pages.size(); ++page) {
    cairo_set_source_rgb(cr, 0, 0, 0);
    DrawText(cr, plan.margin_mm, plan.margin_mm - 4, 3.5, TagSheetHeader(plan, static_cast<int>(page)));
    for (const PlacedTag& tag : plan.pages[page]) DrawTag(cr, family, plan, tag);
    cairo_show_page(cr);
  }
  const cairo_status_t drawn = cairo_status(cr);
  cairo_destroy(cr);
  cairo_surface_finish(surface);
  const cairo_status_t finished = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  const cairo_status_t status = drawn != CAIRO_STATUS_SUCCESS ? drawn : finished;
  if (status != CAIRO_STATUS_SUCCESS) {
    *error = std::string("cairo could not write the PDF: ") + cairo_status_to_string(status);
    return false;
  }
  return true;
}

}  // namespace dltsync
