#include "trailpatch/gui/image_view.h"

#include "trailpatch/patch/status.h"

#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>

#include <algorithm>
#include <cmath>

namespace trailpatch {
namespace {

const char* FootLetter(Foot f) { return f == Foot::kLeft ? "L" : f == Foot::kRight ? "R" : "?"; }

}  // namespace

QImage ToQImage(const RgbImage& img) {
  QImage q(img.width, img.height, QImage::Format_RGB888);
  for (int y = 0; y < img.height; ++y) {
    uchar* row = q.scanLine(y);
    for (int x = 0; x < img.width; ++x) {
      const Rgb8& p = img(x, y);
      row[3 * x] = p.r;
      row[3 * x + 1] = p.g;
      row[3 * x + 2] = p.b;
    }
  }
  return q;
}

// Depth colourised near = warm, far = cool over the frame's 2nd..98th percentile; invalid black.
QImage DepthToQImage(const DepthImage& d) {
  std::vector<float> valid;
  valid.reserve(d.size());
  for (float z : d.data)
    if (std::isfinite(z) && z > 0) valid.push_back(z);
  float lo = 0.5f, hi = 4.0f;
  if (valid.size() > 10) {
    const size_t a = valid.size() * 2 / 100, b = valid.size() * 98 / 100;
    std::nth_element(valid.begin(), valid.begin() + a, valid.end());
    lo = valid[a];
    std::nth_element(valid.begin(), valid.begin() + b, valid.end());
    hi = valid[b];
    if (!(hi > lo)) hi = lo + 0.1f;
  }
  QImage q(d.width, d.height, QImage::Format_RGB888);
  for (int y = 0; y < d.height; ++y) {
    uchar* row = q.scanLine(y);
    for (int x = 0; x < d.width; ++x) {
      const float z = d(x, y);
      QColor c(0, 0, 0);
      if (std::isfinite(z) && z > 0) {
        const double t = std::clamp((z - lo) / (hi - lo), 0.0f, 1.0f);
        c = QColor::fromHsvF(0.66 * t, 0.85, 0.95);
      }
      row[3 * x] = static_cast<uchar>(c.red());
      row[3 * x + 1] = static_cast<uchar>(c.green());
      row[3 * x + 2] = static_cast<uchar>(c.blue());
    }
  }
  return q;
}

// Green for a valid patch; each rejection its own colour (README "The annotate window").
QColor StatusColor(FitStatus s) {
  const StatusColour c = ColourOfStatus(s);  // One colour per status (patch/status.h).
  return QColor(c.r, c.g, c.b);
}

QColor FootColor(Foot f) {
  switch (f) {
    case Foot::kLeft: return QColor(0, 220, 255);
    case Foot::kRight: return QColor(255, 60, 160);
    default: return QColor(255, 255, 0);
  }
}

ImageView::ImageView(int width, int height, double scale, QWidget* parent)
    : QWidget(parent), width_(width), height_(height), scale_(scale) {
  setFixedSize(static_cast<int>(std::lround(width * scale)),
               static_cast<int>(std::lround(height * scale)));
  setFocusPolicy(Qt::StrongFocus);
  setMouseTracking(false);
  setCursor(Qt::CrossCursor);
}

void ImageView::SetImage(const QImage& image, const QString& message) {
  image_ = image;
  message_ = message;
  update();
}

void ImageView::SetOverlays(std::vector<Marker> markers, std::vector<Outline> outlines) {
  markers_ = std::move(markers);
  outlines_ = std::move(outlines);
  update();
}

void ImageView::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), Qt::black);
  if (!image_.isNull()) p.drawImage(QRectF(0, 0, width_ * scale_, height_ * scale_), image_);
  if (!message_.isEmpty()) {
    p.setPen(Qt::white);
    p.drawText(rect().adjusted(10, 10, -10, -10), Qt::AlignCenter | Qt::TextWordWrap, message_);
  }
  p.setRenderHint(QPainter::Antialiasing, true);
  for (const Outline& o : outlines_) {
    if (o.px.size() < 2) continue;
    QPainterPath path(ToWidget(o.px[0]));
    for (size_t i = 1; i < o.px.size(); ++i) path.lineTo(ToWidget(o.px[i]));
    path.closeSubpath();
    p.setPen(QPen(o.color, o.selected ? 2.5 : 1.5));
    p.setBrush(Qt::NoBrush);
    p.drawPath(path);
  }
  for (const Marker& m : markers_) {
    const QPointF c = ToWidget(m.pixel);
    const QColor col = FootColor(m.foot);
    p.setPen(QPen(Qt::black, 3));
    p.drawEllipse(c, 6, 6);
    p.setPen(QPen(m.selected ? Qt::white : col, m.selected ? 2.5 : 1.5));
    p.drawEllipse(c, 6, 6);
    p.drawLine(c + QPointF(-9, 0), c + QPointF(-3, 0));
    p.drawLine(c + QPointF(3, 0), c + QPointF(9, 0));
    p.drawLine(c + QPointF(0, -9), c + QPointF(0, -3));
    p.drawLine(c + QPointF(0, 3), c + QPointF(0, 9));
    const QString label = QString("#%1 %2%3").arg(m.id).arg(FootLetter(m.foot)).arg(m.has_error ? " !" : "");
    p.setPen(Qt::black);
    p.drawText(c + QPointF(11, -7), label);
    p.setPen(m.has_error ? QColor(255, 80, 80) : col);
    p.drawText(c + QPointF(10, -8), label);
  }
}

void ImageView::mousePressEvent(QMouseEvent* e) {
  setFocus();
  if (on_press) on_press(e->button(), ToPixel(e->localPos()));
}

void ImageView::mouseMoveEvent(QMouseEvent* e) {
  if (on_move && (e->buttons() & Qt::LeftButton)) on_move(ToPixel(e->localPos()));
}

void ImageView::mouseReleaseEvent(QMouseEvent* e) {
  if (on_release) on_release(e->button(), ToPixel(e->localPos()));
}

}  // namespace trailpatch
