!!TS1.0
pass_through();
dot_product_depth_replace_1of2(tex0);
dot_product_depth_replace_2of2(tex0);
