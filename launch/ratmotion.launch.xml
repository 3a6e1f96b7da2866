<!--
  Start ratmotion_node with the installed parameter file:
    ros2 launch ratmotion_ros ratmotion.launch.xml [namespace:=/robot]
      [params_file:=my_params.yaml] [scheme:=g2|g1|c2]
  `scheme` overrides the parameter file's value.
-->
<launch>
  <arg name="namespace" default=""
       description="namespace of the node and of its relative topics"/>
  <arg name="params_file" default="$(find-pkg-share ratmotion_ros)/config/ratmotion.yaml"
       description="parameter file of the node"/>
  <arg name="scheme" default="g2" description="interpolation scheme: 'g2', 'g1' or 'c2'"/>
  <node pkg="ratmotion_ros" exec="ratmotion_node" name="ratmotion" namespace="$(var namespace)"
        output="screen">
    <param from="$(var params_file)"/>
    <param name="scheme" value="$(var scheme)"/>
  </node>
</launch>
