<?xml version="1.0" encoding="UTF-8"?>
<MRML>
  <VolumeProperty selected="false" hideFromEditors="false" name="Opacity only" gradientOpacity="4 0 1 255 1" userTags="" specularPower="32" scalarOpacity="6 20 0 60 0.9 140 0.4" id="vtkMRMLVolumePropertyNode1" specular="0.3" shade="0" ambient="0.2" colorTransfer="8 20 0 0 0 140 0 0 0" selectable="true" diffuse="0.7" interpolation="1" effectiveRange="20 140"/>
</MRML>
