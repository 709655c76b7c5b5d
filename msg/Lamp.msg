# One lamp seen in one image. Pixel quantities are in the undistorted (rectified) pixel frame of
# camera_info's projection matrix P: pixel centres at integer coordinates, origin top-left.
string id            # map lamp id once identified by localization; empty while unidentified
uint32 track_id      # tracker id, stable while the lamp stays in view (0 = not tracked)
float64 u            # centre of the lamp rectangle (px)
float64 v            # centre of the lamp rectangle (px)
float64 theta        # long axis from +u toward +v (rad), in (-pi/2, pi/2]
uint32 area          # pixels of the visible component in the raw image
bool partial         # cut by the image border or by the edge of the valid undistorted region
bool recovered       # partial lamp completed from its known rectangle
float64 cog_u        # paper eq. 6: luminance-weighted centre of gravity (px, undistorted)
float64 cog_v
float64 length       # measured long side (px, undistorted)
float64 width        # measured short side (px, undistorted)
float64 reliability  # 0..1: how much the measurement can be trusted
float64 sigma_u      # 1-sigma uncertainty of u, v (px) and theta (rad)
float64 sigma_v
float64 sigma_theta
