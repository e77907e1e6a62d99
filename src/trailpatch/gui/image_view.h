// The annotator's recording image (Qt5 Widgets): the frame at a fixed scale with the footsteps
// and their patch outlines drawn over it, and the colours and image conversions the window uses.
// It draws and reports mouse events in image pixels; what they do is AnnotatorController's.
#pragma once

#include <QColor>
#include <QImage>
#include <QString>
#include <QWidget>

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "trailpatch/annotation/annotation.h"
#include "trailpatch/patch/fit.h"
#include "trailpatch/codec/image.h"

namespace trailpatch {

QImage ToQImage(const RgbImage& img);
// Depth colourised near = warm, far = cool over the frame's 2nd..98th percentile; invalid black.
QImage DepthToQImage(const DepthImage& d);
// A status's colour: the one the report's 3D scene draws it with (patch/status.h, the slides').
QColor StatusColor(FitStatus s);
QColor FootColor(Foot f);

class ImageView : public QWidget {
 public:
  struct Marker {
    Eigen::Vector2d pixel;
    int id = 0;
    Foot foot = Foot::kUnknown;
    bool selected = false;
    bool has_error = false;
  };
  struct Outline {
    std::vector<Eigen::Vector2d> px;
    QColor color;
    bool selected = false;
  };

  // [px] Image pixel coordinates, centres at integers.
  std::function<void(Qt::MouseButton, const Eigen::Vector2d&)> on_press;
  std::function<void(const Eigen::Vector2d&)> on_move;  // With the left button down.
  std::function<void(Qt::MouseButton, const Eigen::Vector2d&)> on_release;

  ImageView(int width, int height, double scale, QWidget* parent);

  // The image, or a message drawn instead (a frame that cannot be read).
  void SetImage(const QImage& image, const QString& message);
  void SetOverlays(std::vector<Marker> markers, std::vector<Outline> outlines);
  double scale() const { return scale_; }

  // Widget position (Qt gives the pointer's screen pixel; its centre is x + 0.5) to image pixel
  // coordinates with pixel centres at integers: u = (x + 0.5) / s - 0.5 (at s = 1, u = x).
  Eigen::Vector2d ToPixel(const QPointF& p) const {
    return {(p.x() + 0.5) / scale_ - 0.5, (p.y() + 0.5) / scale_ - 0.5};
  }
  QPointF ToWidget(const Eigen::Vector2d& u) const {
    return {(u.x() + 0.5) * scale_ - 0.5, (u.y() + 0.5) * scale_ - 0.5};
  }

 protected:
  void paintEvent(QPaintEvent*) override;
  void mousePressEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;
  void mouseReleaseEvent(QMouseEvent* e) override;

 private:
  int width_, height_;
  double scale_;
  QImage image_;
  QString message_;
  std::vector<Marker> markers_;
  std::vector<Outline> outlines_;
};

}  // namespace trailpatch
